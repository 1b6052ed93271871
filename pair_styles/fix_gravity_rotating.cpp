/* ----------------------------------------------------------------------
   drumlmp: fix gravity/rotating (see the header)
------------------------------------------------------------------------- */

#include "fix_gravity_rotating.h"

#include "atom.h"
#include "domain.h"
#include "error.h"
#include "update.h"

#include <cmath>

using namespace LAMMPS_NS;
using namespace FixConst;

FixGravityRotating::FixGravityRotating(LAMMPS *lmp, int narg, char **arg) :
    Fix(lmp, narg, arg), magnitude(0.0), omega(0.0), egrav(0.0), egrav_all(0.0), eflag(0)
{
  if (narg != 5)
    error->all(FLERR, "Illegal fix gravity/rotating command: fix ID group gravity/rotating g omega");
  magnitude = utils::numeric(FLERR, arg[3], false, lmp);
  omega = utils::numeric(FLERR, arg[4], false, lmp);
  // (utils::numeric refuses text that is not a number, and one out of a double's range)

  dynamic_group_allow = 1;
  scalar_flag = 1;          // potential energy in the field
  vector_flag = 1;          // the acceleration of the current step
  size_vector = 3;
  global_freq = 1;
  extscalar = 1;
  extvector = 0;
  energy_global_flag = 1;
  acc[0] = acc[1] = acc[2] = 0.0;
}

int FixGravityRotating::setmask()
{
  return POST_FORCE;
}

void FixGravityRotating::init()
{
  if (!utils::strmatch(update->integrate_style, "^verlet"))
    error->all(FLERR, "Fix gravity/rotating supports run_style verlet only");
  if (domain->dimension != 3) error->all(FLERR, "Fix gravity/rotating needs a 3d simulation");
}

void FixGravityRotating::setup(int vflag)
{
  post_force(vflag);
}

// fix gravity's VECTOR style with xdir = sin(omega t), ydir = -cos(omega t), zdir = 0, in its
// order of operations (the elapsed time as the variable keyword `time` evaluates it)
void FixGravityRotating::set_acceleration()
{
  const double time = update->atime + (update->ntimestep - update->atimestep) * update->dt;
  const double xdir = sin(omega * time);
  const double ydir = -cos(omega * time);
  const double zdir = 0.0;
  const double length = sqrt(xdir * xdir + ydir * ydir + zdir * zdir);
  acc[0] = magnitude * (xdir / length);
  acc[1] = magnitude * (ydir / length);
  acc[2] = magnitude * (zdir / length);
}

void FixGravityRotating::post_force(int /*vflag*/)
{
  set_acceleration();
  const double xacc = acc[0], yacc = acc[1], zacc = acc[2];
  double **x = atom->x;
  double **f = atom->f;
  const double *rmass = atom->rmass;
  const double *mass = atom->mass;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;

  eflag = 0;
  egrav = 0.0;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & groupbit) {
      const double massone = rmass ? rmass[i] : mass[type[i]];
      f[i][0] += massone * xacc;
      f[i][1] += massone * yacc;
      f[i][2] += massone * zacc;
      egrav -= massone * (xacc * x[i][0] + yacc * x[i][1] + zacc * x[i][2]);
    }
}

double FixGravityRotating::compute_scalar()
{
  if (eflag == 0) {
    MPI_Allreduce(&egrav, &egrav_all, 1, MPI_DOUBLE, MPI_SUM, world);
    eflag = 1;
  }
  return egrav_all;
}

double FixGravityRotating::compute_vector(int n)
{
  return acc[n];
}
