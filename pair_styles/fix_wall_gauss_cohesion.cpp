/* ----------------------------------------------------------------------
   drumlmp: fix wall/gauss/cohesion (see fix_wall_gauss_cohesion.h)

   Same law as pair gauss/cohesion with the wall as a sphere of radius 0:
   r = centre-to-surface distance from Region::surface(), rc = radius - sigma,
   F = -2 A (r - rc) / sigma^2 exp(-(r - rc)^2 / sigma^2) along the surface
   normal (negative = toward the wall).  At touching contact, r = radius,
   the pull is 2A/(e sigma).  Works for any region Region::surface()
   handles (plane, cylinder side in, ...); moving regions are followed via
   Region::prematch().  Centres outside the region (deep penetration)
   get no cohesion: the granular wall must keep them in.
------------------------------------------------------------------------- */

#include "fix_wall_gauss_cohesion.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "region.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstring>

using namespace LAMMPS_NS;
using namespace FixConst;

static const char USAGE[] =
    "fix ID group wall/gauss/cohesion A sigma region RegionID [cutoff_extra k]";

/* ---------------------------------------------------------------------- */

FixWallGaussCohesion::FixWallGaussCohesion(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), idregion(nullptr), region(nullptr)
{
  if (narg != 7 && narg != 9) error->all(FLERR, "Illegal fix wall/gauss/cohesion: usage {}", USAGE);

  a = utils::numeric(FLERR, arg[3], false, lmp);
  sigma = utils::numeric(FLERR, arg[4], false, lmp);
  if (a < 0.0) error->all(FLERR, "Fix wall/gauss/cohesion: A must be >= 0, got {}", a);
  if (sigma <= 0.0) error->all(FLERR, "Fix wall/gauss/cohesion: sigma must be > 0, got {}", sigma);

  if (strcmp(arg[5], "region") != 0)
    error->all(FLERR, "Fix wall/gauss/cohesion: expected keyword region, got {}; usage {}", arg[5],
               USAGE);
  idregion = utils::strdup(arg[6]);
  region = domain->get_region_by_id(idregion);
  if (!region) error->all(FLERR, "Fix wall/gauss/cohesion: region {} does not exist", idregion);

  cut_extra = 3.0;
  if (narg == 9) {
    if (strcmp(arg[7], "cutoff_extra") != 0)
      error->all(FLERR, "Fix wall/gauss/cohesion: unknown keyword {}; usage {}", arg[7], USAGE);
    cut_extra = utils::numeric(FLERR, arg[8], false, lmp);
    if (cut_extra <= 0.0)
      error->all(FLERR, "Fix wall/gauss/cohesion: cutoff_extra must be > 0, got {}", cut_extra);
  }

  coef_f = 2.0 * a / (sigma * sigma);
  inv_sig2 = 1.0 / (sigma * sigma);

  scalar_flag = 1;    // total wall cohesion energy
  vector_flag = 1;    // total force on the wall
  size_vector = 3;
  global_freq = 1;
  extscalar = 1;
  extvector = 1;
  energy_global_flag = 1;    // fix_modify energy yes adds it to pe
  virial_global_flag = virial_peratom_flag = 1;
  dynamic_group_allow = 1;

  eflag = 0;
  for (int m = 0; m < 4; m++) ewall[m] = ewall_all[m] = 0.0;
}

/* ---------------------------------------------------------------------- */

FixWallGaussCohesion::~FixWallGaussCohesion()
{
  delete[] idregion;
}

/* ---------------------------------------------------------------------- */

int FixWallGaussCohesion::setmask()
{
  int mask = 0;
  mask |= POST_FORCE;
  mask |= MIN_POST_FORCE;
  return mask;
}

/* ---------------------------------------------------------------------- */

void FixWallGaussCohesion::init()
{
  // the region may have been deleted and redefined since the fix was made
  region = domain->get_region_by_id(idregion);
  if (!region) error->all(FLERR, "Fix wall/gauss/cohesion: region {} does not exist", idregion);
  if (!atom->radius_flag)
    error->all(FLERR, "Fix wall/gauss/cohesion requires atom attribute radius (atom_style sphere)");
  if (utils::strmatch(update->integrate_style, "^respa"))
    error->all(FLERR, "Fix wall/gauss/cohesion does not support run_style respa");
}

/* ---------------------------------------------------------------------- */

void FixWallGaussCohesion::setup(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixWallGaussCohesion::min_setup(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

void FixWallGaussCohesion::post_force(int vflag)
{
  v_init(vflag);

  eflag = 0;
  for (int m = 0; m < 4; m++) ewall[m] = 0.0;

  double **x = atom->x;
  double **f = atom->f;
  double *radius = atom->radius;
  int *mask = atom->mask;
  const int nlocal = atom->nlocal;
  const double reach = (cut_extra - 1.0) * sigma;    // beyond touching contact
  double v[6];

  region->prematch();

  for (int i = 0; i < nlocal; i++) {
    if (!(mask[i] & groupbit)) continue;
    const double rc = radius[i] - sigma;
    const double cutoff = radius[i] + reach;    // = rc + cut_extra * sigma
    if (cutoff <= 0.0) continue;

    const int n = region->surface(x[i][0], x[i][1], x[i][2], cutoff);
    for (int m = 0; m < n; m++) {
      const double r = region->contact[m].r;
      if (r <= 0.0) continue;    // centre on the surface: no normal to act along
      const double delx = region->contact[m].delx;    // surface point -> centre
      const double dely = region->contact[m].dely;
      const double delz = region->contact[m].delz;

      const double dr = r - rc;
      const double g = exp(-dr * dr * inv_sig2);
      const double fwall = -coef_f * dr * g / r;    // times del: < 0 pulls toward the wall
      const double fx = fwall * delx;
      const double fy = fwall * dely;
      const double fz = fwall * delz;

      f[i][0] += fx;
      f[i][1] += fy;
      f[i][2] += fz;
      ewall[0] -= a * g;
      ewall[1] -= fx;
      ewall[2] -= fy;
      ewall[3] -= fz;

      if (evflag) {
        v[0] = fx * delx;
        v[1] = fy * dely;
        v[2] = fz * delz;
        v[3] = fx * dely;
        v[4] = fx * delz;
        v[5] = fy * delz;
        v_tally(i, v);
      }
    }
  }
}

/* ---------------------------------------------------------------------- */

void FixWallGaussCohesion::min_post_force(int vflag)
{
  post_force(vflag);
}

/* ---------------------------------------------------------------------- */

double FixWallGaussCohesion::compute_scalar()
{
  // sum over ranks once per step
  if (eflag == 0) {
    MPI_Allreduce(ewall, ewall_all, 4, MPI_DOUBLE, MPI_SUM, world);
    eflag = 1;
  }
  return ewall_all[0];
}

/* ---------------------------------------------------------------------- */

double FixWallGaussCohesion::compute_vector(int n)
{
  if (eflag == 0) {
    MPI_Allreduce(ewall, ewall_all, 4, MPI_DOUBLE, MPI_SUM, world);
    eflag = 1;
  }
  return ewall_all[n + 1];
}
