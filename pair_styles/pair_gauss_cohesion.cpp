/* ----------------------------------------------------------------------
   drumlmp: pair style gauss/cohesion (see pair_gauss_cohesion.h)

   U(r)  = -A exp(-(r - rc)^2 / sigma^2),          rc = ri + rj - sigma
   F_r   = -dU/dr = -2 A (r - rc) / sigma^2 exp(-(r - rc)^2 / sigma^2)

   F_r < 0 (attraction) for r > rc, F_r > 0 (repulsion) inside the well,
   r < rc; the repulsive branch is part of the model (paper's Eq. 4).
   At contact, r = ri + rj = rc + sigma:   |F| = 2A / (e sigma)
   Largest pull, r = rc + sigma/sqrt(2):   |F| = sqrt(2/e) A / sigma

   Range: a pair interacts while r < rc + k sigma, k = cutoff_extra
   (default 3).  At k = 3 the force is 6 e^-9 A/sigma = 8.6e-4 of its
   maximum and U = -1.2e-4 A, so the truncation is invisible next to the
   granular contact forces.  With sigma = 0.01 d that is r < 1.02 d.

   Neighbour lists (keyword "neigh"):
     plain (default): ordinary half list, cutoff from init_one() =
       largest radii of the two types + (k-1) sigma; exact for any skin.
     size: the granular size list (pairs with r < ri + rj + skin).  Under
       hybrid/overlay with gran/hooke/history it is a copy of the granular
       list, not a second build: 32000-grain chute bench, 1 core, cohesion
       costs x1.6 instead of x2.0.  Needs reach (k-1) sigma < skin (checked).
       Not exact: LAMMPS rebuilds once an atom has moved skin/2, so a pair
       may close in by up to skin, and one that closes by more than
       skin - (k-1) sigma misses its pre-contact pull until the next
       rebuild (contacts themselves are never missed).
------------------------------------------------------------------------- */

#include "pair_gauss_cohesion.h"
#include "gauss_well_tables.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "utils.h"

#include <cmath>
#include <cstring>
#include <limits>

using namespace LAMMPS_NS;

/* ---------------------------------------------------------------------- */

PairGaussCohesion::PairGaussCohesion(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  restartinfo = 1;
  writedata = 1;
  finitecutflag = 1;    // range depends on the atoms' radii
  reinitflag = 0;       // no fix adapt support: coefficients are derived in init_one()

  cut_extra_global = 3.0;
  list_mode = LIST_PLAIN;
  maxrad = nullptr;
  maxrad_all = 0.0;
}

/* ---------------------------------------------------------------------- */

PairGaussCohesion::~PairGaussCohesion()
{
  if (copymode) return;
  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);
    tables.destroy(memory);
    memory->destroy(maxrad);
  }
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  double **x = atom->x;
  double **f = atom->f;
  double *radius = atom->radius;
  int *type = atom->type;
  int nlocal = atom->nlocal;
  double *special_lj = force->special_lj;
  int newton_pair = force->newton_pair;

  // a plain list is sized for the radii seen at init: catch growth
  if (list_mode == LIST_PLAIN && neighbor->ago == 0) check_radii();

  int inum = list->inum;
  int *ilist = list->ilist;
  int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;

  double evdwl = 0.0;

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xtmp = x[i][0];
    const double ytmp = x[i][1];
    const double ztmp = x[i][2];
    const double radi = radius[i];
    const int itype = type[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];
    const double *reach_i = tables.reach[itype];

    for (int jj = 0; jj < jnum; jj++) {
      int j = jlist[jj];
      const double factor_lj = special_lj[sbmask(j)];
      j &= NEIGHMASK;

      const double delx = xtmp - x[j][0];
      const double dely = ytmp - x[j][1];
      const double delz = ztmp - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const int jtype = type[j];

      // cheap reject before sqrt/exp: most listed pairs are out of range
      const double radsum = radi + radius[j];
      const double cut = radsum + reach_i[jtype];
      if (cut <= 0.0 || rsq >= cut * cut) continue;

      const double r = sqrt(rsq);
      const double dr = r - (radsum - tables.sigma[itype][jtype]);    // r - rc
      const double g = exp(-dr * dr * tables.inv_sig2[itype][jtype]);
      // force on i is del * fpair; fpair < 0 pulls i toward j (r > rc)
      const double fpair = -factor_lj * tables.coef_f[itype][jtype] * dr * g / r;

      f[i][0] += delx * fpair;
      f[i][1] += dely * fpair;
      f[i][2] += delz * fpair;
      if (newton_pair || j < nlocal) {
        f[j][0] -= delx * fpair;
        f[j][1] -= dely * fpair;
        f[j][2] -= delz * fpair;
      }

      if (eflag)
        evdwl = factor_lj * (-tables.a[itype][jtype] * g - tables.offset[itype][jtype]);
      if (evflag) ev_tally(i, j, nlocal, newton_pair, evdwl, 0.0, fpair, delx, dely, delz);
    }
  }

  if (vflag_fdotr) virial_fdotr_compute();
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::allocate()
{
  allocated = 1;
  const int np1 = atom->ntypes + 1;

  memory->create(setflag, np1, np1, "pair:setflag");
  for (int i = 1; i < np1; i++)
    for (int j = i; j < np1; j++) setflag[i][j] = 0;

  memory->create(cutsq, np1, np1, "pair:cutsq");
  tables.allocate(memory, atom->ntypes);
  memory->create(maxrad, np1, "pair:maxrad");
  for (int i = 0; i < np1; i++) maxrad[i] = 0.0;
}

/* ----------------------------------------------------------------------
   pair_style gauss/cohesion [cutoff_extra] [neigh plain|size]
------------------------------------------------------------------------- */

void PairGaussCohesion::settings(int narg, char **arg)
{
  int iarg = 0;
  if (narg > 0 && strcmp(arg[0], "neigh") != 0) {
    cut_extra_global = utils::numeric(FLERR, arg[0], false, lmp);
    if (cut_extra_global <= 0.0)
      error->all(FLERR, "Pair style gauss/cohesion: cutoff_extra must be > 0 (in units of sigma)");
    iarg = 1;
  }
  while (iarg < narg) {
    if (strcmp(arg[iarg], "neigh") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style gauss/cohesion neigh", error);
      if (strcmp(arg[iarg + 1], "plain") == 0)
        list_mode = LIST_PLAIN;
      else if (strcmp(arg[iarg + 1], "size") == 0)
        list_mode = LIST_SIZE;
      else
        error->all(FLERR, "Pair style gauss/cohesion: neigh must be plain or size, not {}",
                   arg[iarg + 1]);
      iarg += 2;
    } else {
      error->all(FLERR,
                 "Pair style gauss/cohesion: unknown argument {} "
                 "(usage: pair_style gauss/cohesion [cutoff_extra] [neigh plain|size])",
                 arg[iarg]);
    }
  }

  // a new global cutoff resets the explicitly set ones, as lj/cut does
  if (allocated) tables.reset_cut_extra(atom->ntypes, setflag, cut_extra_global);
}

/* ----------------------------------------------------------------------
   pair_coeff I J A sigma [cutoff_extra]
------------------------------------------------------------------------- */

void PairGaussCohesion::coeff(int narg, char **arg)
{
  if (!allocated) allocate();
  tables.coeff(lmp, "gauss/cohesion", narg, arg, cut_extra_global, setflag);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::init_style()
{
  if (!atom->radius_flag)
    error->all(FLERR, "Pair style gauss/cohesion requires atom attribute radius (atom_style sphere)");

  set_max_radii();

  // REQ_HISTORY only marks touching pairs (masked off by NEIGHMASK in compute()),
  // but it makes the request identical to gran/hooke/history's, so under hybrid/overlay
  // LAMMPS copies that list instead of building a second one
  if (list_mode == LIST_SIZE)
    neighbor->add_request(this, NeighConst::REQ_SIZE | NeighConst::REQ_HISTORY);
  else
    neighbor->add_request(this);
}

/* ----------------------------------------------------------------------
   largest radius per type, over owned atoms on all ranks and atoms that
   fix pour / fix deposit will insert later (as pair gran/hooke does)
------------------------------------------------------------------------- */

void PairGaussCohesion::set_max_radii()
{
  const int ntypes = atom->ntypes;
  double *onerad = new double[ntypes + 1];
  for (int i = 0; i <= ntypes; i++) onerad[i] = 0.0;

  for (const char *style : {"^pour", "^deposit"}) {
    for (auto *ifix : modify->get_fix_by_style(style)) {
      for (int itype = 1; itype <= ntypes; itype++) {
        int dim = itype;
        auto *rad = (double *) ifix->extract("radius", dim);
        if (rad) onerad[itype] = MAX(onerad[itype], *rad);
      }
    }
  }

  double *radius = atom->radius;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) onerad[type[i]] = MAX(onerad[type[i]], radius[i]);

  MPI_Allreduce(onerad, maxrad, ntypes + 1, MPI_DOUBLE, MPI_MAX, world);
  delete[] onerad;

  maxrad_all = 0.0;
  for (int i = 1; i <= ntypes; i++) maxrad_all = MAX(maxrad_all, maxrad[i]);
}

/* ----------------------------------------------------------------------
   plain lists are cut at the radii seen at init: an atom that grew since
   (fix adapt, a data file read mid-run) would silently lose neighbours
------------------------------------------------------------------------- */

void PairGaussCohesion::check_radii()
{
  double *radius = atom->radius;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    if (radius[i] > maxrad[type[i]] * (1.0 + 1.0e-12))
      error->one(FLERR,
                 "Pair gauss/cohesion: atom radius {} of type {} exceeds {} used to size the "
                 "neighbour list; start a new run after changing radii",
                 radius[i], type[i], maxrad[type[i]]);
  }
}

/* ---------------------------------------------------------------------- */

double PairGaussCohesion::init_one(int i, int j)
{
  tables.mix_and_derive(this, offset_flag, i, j, setflag);
  double **const reach = tables.reach;
  double **const sigma = tables.sigma;
  double **const cut_extra = tables.cut_extra;

  if (list_mode == LIST_SIZE && reach[i][j] >= neighbor->skin)
    error->all(FLERR,
               "Pair gauss/cohesion with neigh size: types {} {} reach {} beyond contact "
               "((cutoff_extra - 1) * sigma) but the neighbor skin is only {}: "
               "raise the skin above it or use neigh plain",
               i, j, reach[i][j], neighbor->skin);

  // types without atoms yet get the largest radius so the cutoff is never 0
  const double radi = (maxrad[i] > 0.0) ? maxrad[i] : maxrad_all;
  const double radj = (maxrad[j] > 0.0) ? maxrad[j] : maxrad_all;
  double cut = MAX(radi + radj + reach[i][j], cut_extra[i][j] * sigma[i][j]);
  // size lists hold r < ri + rj + skin whatever the cutoff, which then only sizes
  // ghosts and bins; returning the granular styles' value lets hybrid share one list
  if (list_mode == LIST_SIZE) cut = MAX(radi + radj, cut_extra[i][j] * sigma[i][j]);

  // A = 0 (e.g. frozen wall-wall pairs): make compute() reject the pair before sqrt/exp
  if (tables.a[i][j] == 0.0) reach[i][j] = reach[j][i] = -std::numeric_limits<double>::max();

  return cut;
}

/* ----------------------------------------------------------------------
   i, j are atom indices: their radii define rc (pair_write uses atoms 0
   and 1, so create two atoms of the wanted radii before pair_write)
------------------------------------------------------------------------- */

double PairGaussCohesion::single(int i, int j, int itype, int jtype, double rsq,
                                 double /*factor_coul*/, double factor_lj, double &fforce)
{
  const double radsum = atom->radius[i] + atom->radius[j];
  const double cut = radsum + tables.reach[itype][jtype];
  if (cut <= 0.0 || rsq >= cut * cut) {
    fforce = 0.0;
    return 0.0;
  }
  const double r = sqrt(rsq);
  const double dr = r - (radsum - tables.sigma[itype][jtype]);
  const double g = exp(-dr * dr * tables.inv_sig2[itype][jtype]);
  fforce = -factor_lj * tables.coef_f[itype][jtype] * dr * g / r;
  return factor_lj * (-tables.a[itype][jtype] * g - tables.offset[itype][jtype]);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  tables.write_restart(fp, atom->ntypes, setflag);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  tables.read_restart(fp, atom->ntypes, comm->me, world, error, setflag);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::write_restart_settings(FILE *fp)
{
  fwrite(&cut_extra_global, sizeof(double), 1, fp);
  fwrite(&list_mode, sizeof(int), 1, fp);
  fwrite(&offset_flag, sizeof(int), 1, fp);
  fwrite(&mix_flag, sizeof(int), 1, fp);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &cut_extra_global, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &list_mode, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &offset_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &mix_flag, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&cut_extra_global, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&list_mode, 1, MPI_INT, 0, world);
  MPI_Bcast(&offset_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&mix_flag, 1, MPI_INT, 0, world);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::write_data(FILE *fp)
{
  tables.write_data(fp, atom->ntypes);
}

/* ---------------------------------------------------------------------- */

void PairGaussCohesion::write_data_all(FILE *fp)
{
  tables.write_data_all(fp, atom->ntypes);
}
