/* ----------------------------------------------------------------------
   drumlmp: pair style gran/hooke/history/gauss (see the header)

   Contact part: the algorithm of LAMMPS' src/GRANULAR/
   pair_gran_hooke_history.cpp (22 Jul 2025), statement for statement in
   the same floating-point order, so that with A = 0 the trajectories are
   bit-identical to gran/hooke/history (tests/test_fused_pair.py checks it,
   including frozen wall grains and restarts).  Rigid bodies (fix rigid
   masses) are not supported: init_style() stops with an error.

   Cohesive part (pairs with A > 0):
     F_r = -dU/dr = -2 A (r - rc) / sigma^2 exp(-(r - rc)^2 / sigma^2)
   added to the normal force of touching pairs AFTER the Coulomb limit
   (which uses the elastic + damping normal force only), and applied alone
   to pairs with ri + rj <= r < rc + k sigma.

   Neighbour list: one plain half list with REQ_HISTORY, cut per type pair
   at the contact range of gran/hooke/history (largest dynamic + dynamic /
   frozen radii) plus the cohesive reach (k - 1) sigma when A > 0, plus the
   skin: exact for any skin.  A plain list carries no "touching at build"
   bit, so beyond_contact = 1 tells FixNeighHistory to look up every listed
   pair in the partner list (the partners are the touching pairs of the
   previous list, as for gran/hooke/history).
------------------------------------------------------------------------- */

#include "pair_gran_hooke_history_gauss.h"
#include "gauss_well_kernel.h"
#include "gauss_well_tables.h"

#include "fix_neigh_history_abi.h"

#include "atom.h"
#include "comm.h"
#include "error.h"
#include "fix.h"
#include "force.h"
#include "memory.h"
#include "modify.h"
#include "neigh_list.h"
#include "neighbor.h"
#include "update.h"
#include "utils.h"

#include <cmath>
#include <cstdint>
#include <cstring>

using namespace LAMMPS_NS;

static const char STYLE[] = "gran/hooke/history/gauss";
static constexpr double CUT_EXTRA_MAX = 26.0;

/* ---------------------------------------------------------------------- */

PairGranHookeHistoryGauss::PairGranHookeHistoryGauss(LAMMPS *lmp) : Pair(lmp)
{
  single_enable = 1;
  no_virial_fdotr_compute = 1;
  centroidstressflag = CENTROID_NOTAVAIL;
  finitecutflag = 1;
  restartinfo = 1;
  writedata = 1;
  reinitflag = 0;
  size_history = 3;

  single_extra = 10;
  svector = new double[10];

  neighprev = 0;
  freeze_group_bit = 0;
  dt = 0.0;

  // history is kept for every listed pair found in the partner list (plain list, no touch bit)
  beyond_contact = 1;
  nondefault_history_transfer = 0;

  kn = kt = gamman = gammat = xmu = 0.0;
  dampflag = limit_damping = 0;
  cut_extra_global = 3.0;

  onerad_dynamic = onerad_frozen = maxrad_dynamic = maxrad_frozen = nullptr;
  cohesive = nullptr;
  any_cohesive = 0;
  uniform_well = 0;
  uniform_stale = 1;
  radius_equal = 0.0;
  well.grow(WellBatch::CHUNK);

  // placeholder fix, replaced by FixNeighHistory in init_style(), so that the
  // history fix keeps this position in the fix list (as gran styles do)
  fix_history = nullptr;
  id_history = "NEIGH_HISTORY_HH" + std::to_string(instance_me);
  id_dummy = "NEIGH_HISTORY_HH_DUMMY" + std::to_string(instance_me);
  fix_dummy = modify->add_fix(id_dummy + " all DUMMY");
}

/* ---------------------------------------------------------------------- */

PairGranHookeHistoryGauss::~PairGranHookeHistoryGauss()
{
  if (copymode) return;

  delete[] svector;

  if (!fix_history)
    modify->delete_fix(id_dummy);
  else
    modify->delete_fix(id_history);

  if (allocated) {
    memory->destroy(setflag);
    memory->destroy(cutsq);

    delete[] onerad_dynamic;
    delete[] onerad_frozen;
    delete[] maxrad_dynamic;
    delete[] maxrad_frozen;

    tables.destroy(memory);
    memory->destroy(cohesive);
  }
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::compute(int eflag, int vflag)
{
  ev_init(eflag, vflag);

  // the plain list is cut at the radii seen at init: catch growth
  if (neighbor->ago == 0) check_radii();

  if (uniform_stale) resolve_uniform();

  if (!any_cohesive)
    eval<0, 0>(eflag);
  else if (uniform_well && equal_radii())
    eval<1, 2>(eflag);
  else if (uniform_well)
    eval<1, 1>(eflag);
  else
    eval<1, 0>(eflag);
}

/* ----------------------------------------------------------------------
   one well for every cohesive type pair (bit for bit): the batch need not
   carry the constants
------------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::resolve_uniform()
{
  uniform_stale = 0;
  uniform_well = 0;
  const CohParam *first = nullptr;
  for (const CohParam &cp : cohpar) {
    if (!cp.coh) continue;
    if (!first) {
      first = &cp;
      continue;
    }
    if (memcmp(&cp.sigma, &first->sigma, sizeof(double)) != 0 ||
        memcmp(&cp.inv_sig2, &first->inv_sig2, sizeof(double)) != 0 ||
        memcmp(&cp.coef_f, &first->coef_f, sizeof(double)) != 0 ||
        memcmp(&cp.a, &first->a, sizeof(double)) != 0 ||
        memcmp(&cp.offset, &first->offset, sizeof(double)) != 0)
      return;
  }
  if (!first) return;
  well_par = *first;
  uniform_well = 1;
}

/* ----------------------------------------------------------------------
   1 if every owned and ghost atom has one radius (kept in radius_equal);
   run on every step, since fix adapt may change radii between list builds
------------------------------------------------------------------------- */

int PairGranHookeHistoryGauss::equal_radii()
{
  const double *radius = atom->radius;
  const int nall = atom->nlocal + atom->nghost;
  if (nall == 0) return 0;
  const double r0 = radius[0];
  int differ = 0;
  for (int i = 0; i < nall; i++) differ |= radius[i] != r0;    // no early exit: vectorises
  radius_equal = r0;
  return !differ;
}

/* ----------------------------------------------------------------------
   the contact loop of gran/hooke/history; with COH, every pair inside the
   Gaussian well (touching or not) also joins a batch that flush_well()
   evaluates and applies (the cohesion is a central force, so it adds to
   the contact force of a touching pair wherever it is summed)
------------------------------------------------------------------------- */

template <int COH, int UNIFORM> void PairGranHookeHistoryGauss::eval(int eflag)
{
  double fx, fy, fz, evdwl;
  double r, rinv, rsqinv;
  double vr1, vr2, vr3, vnnr, vn1, vn2, vn3, vt1, vt2, vt3;
  double wr1, wr2, wr3;
  double vtr1, vtr2, vtr3, vrel;
  double mi, mj, meff, damp, ccel, tor1, tor2, tor3;
  double fn, fs, fs1, fs2, fs3;
  double shrmag, rsht;
  double *shear;

  int shearupdate = 1;
  if (update->setupflag) shearupdate = 0;

  double **x = atom->x;
  double **v = atom->v;
  double **f = atom->f;
  double **omega = atom->omega;
  double **torque = atom->torque;
  const double *radius = atom->radius;
  const double *rmass = atom->rmass;
  const int *mask = atom->mask;
  const int *type = atom->type;
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;

  // members as locals: the force stores below could alias them otherwise
  const double kn = this->kn, kt = this->kt, gamman = this->gamman, gammat = this->gammat;
  const double xmu = this->xmu, dt = this->dt;
  const int limit_damping = this->limit_damping;
  const int freeze_group_bit = this->freeze_group_bit;
  const CohParam *const cpar = cohpar.data();
  const int ntp = atom->ntypes + 1;

  const int inum = list->inum;
  const int *ilist = list->ilist;
  const int *numneigh = list->numneigh;
  int **firstneigh = list->firstneigh;
  int **firsttouch = fix_history->firstflag;
  double **firstshear = fix_history->firstvalue;

  evdwl = 0.0;

  // the well's batch, filled branch-free: each pair writes the next slot, kept only if the
  // pair lies inside the well
  int nwell = 0;
  WellBatch::Slots w = well.slots();

  for (int ii = 0; ii < inum; ii++) {
    const int i = ilist[ii];
    const double xtmp = x[i][0];
    const double ytmp = x[i][1];
    const double ztmp = x[i][2];
    const double radi = radius[i];
    [[maybe_unused]] const CohParam *const cp_i = cpar + type[i] * ntp;
    int *touch = firsttouch[i];
    double *allshear = firstshear[i];
    const int *jlist = firstneigh[i];
    const int jnum = numneigh[i];

    if (COH && nwell + jnum > well.capacity()) {
      flush_well<UNIFORM>(nwell, eflag);
      nwell = 0;
      if (jnum > well.capacity()) well.grow(jnum);
      w = well.slots();
    }

    for (int jj = 0; jj < jnum; jj++) {
      int j = jlist[jj];
      j &= NEIGHMASK;

      const double delx = xtmp - x[j][0];
      const double dely = ytmp - x[j][1];
      const double delz = ztmp - x[j][2];
      const double rsq = delx * delx + dely * dely + delz * delz;
      const double radj = radius[j];
      const double radsum = radi + radj;

      if (COH) {
        const CohParam &cp = cp_i[type[j]];
        const double cut = radsum + cp.reach;
        w.ij[nwell] = pack_pair(i, j);
        w.dx[nwell] = delx;
        w.dy[nwell] = dely;
        w.dz[nwell] = delz;
        if (UNIFORM != 2) w.rc[nwell] = radsum - cp.sigma;
        if (!UNIFORM) {
          w.p[nwell] = (int) (&cp - cpar);
          w.rsq[nwell] = rsq;
          w.inv_sig2[nwell] = cp.inv_sig2;
          w.coef_f[nwell] = cp.coef_f;
        }
        nwell += cp.coh & (rsq < cut * cut);
      }

      if (rsq >= radsum * radsum) {

        // unset non-touching neighbors

        touch[jj] = 0;
        shear = &allshear[3 * jj];
        shear[0] = 0.0;
        shear[1] = 0.0;
        shear[2] = 0.0;

      } else {
        r = sqrt(rsq);
        rinv = 1.0 / r;
        rsqinv = 1.0 / rsq;

        // relative translational velocity

        vr1 = v[i][0] - v[j][0];
        vr2 = v[i][1] - v[j][1];
        vr3 = v[i][2] - v[j][2];

        // normal component

        vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
        vn1 = delx * vnnr * rsqinv;
        vn2 = dely * vnnr * rsqinv;
        vn3 = delz * vnnr * rsqinv;

        // tangential component

        vt1 = vr1 - vn1;
        vt2 = vr2 - vn2;
        vt3 = vr3 - vn3;

        // relative rotational velocity

        wr1 = (radi * omega[i][0] + radj * omega[j][0]) * rinv;
        wr2 = (radi * omega[i][1] + radj * omega[j][1]) * rinv;
        wr3 = (radi * omega[i][2] + radj * omega[j][2]) * rinv;

        // meff = effective mass of pair of particles
        // if I or J is frozen, meff is other particle

        mi = rmass[i];
        mj = rmass[j];

        meff = mi * mj / (mi + mj);
        if (mask[i] & freeze_group_bit) meff = mj;
        if (mask[j] & freeze_group_bit) meff = mi;

        // normal forces = Hookian contact + normal velocity damping

        damp = meff * gamman * vnnr * rsqinv;
        ccel = kn * (radsum - r) * rinv - damp;
        if (limit_damping && (ccel < 0.0)) ccel = 0.0;

        // relative velocities

        vtr1 = vt1 - (delz * wr2 - dely * wr3);
        vtr2 = vt2 - (delx * wr3 - delz * wr1);
        vtr3 = vt3 - (dely * wr1 - delx * wr2);
        vrel = vtr1 * vtr1 + vtr2 * vtr2 + vtr3 * vtr3;
        vrel = sqrt(vrel);

        // shear history effects

        touch[jj] = 1;
        shear = &allshear[3 * jj];

        if (shearupdate) {
          shear[0] += vtr1 * dt;
          shear[1] += vtr2 * dt;
          shear[2] += vtr3 * dt;
        }
        shrmag = sqrt(shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);

        // rotate shear displacements

        rsht = shear[0] * delx + shear[1] * dely + shear[2] * delz;
        rsht *= rsqinv;
        if (shearupdate) {
          shear[0] -= rsht * delx;
          shear[1] -= rsht * dely;
          shear[2] -= rsht * delz;
        }

        // tangential forces = shear + tangential velocity damping

        fs1 = -(kt * shear[0] + meff * gammat * vtr1);
        fs2 = -(kt * shear[1] + meff * gammat * vtr2);
        fs3 = -(kt * shear[2] + meff * gammat * vtr3);

        // rescale frictional displacements and forces if needed
        // (Coulomb limit on the elastic + damping normal force, without cohesion)

        fs = sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
        fn = xmu * fabs(ccel * r);

        if (fs > fn) {
          if (shrmag != 0.0) {
            shear[0] =
                (fn / fs) * (shear[0] + meff * gammat * vtr1 / kt) - meff * gammat * vtr1 / kt;
            shear[1] =
                (fn / fs) * (shear[1] + meff * gammat * vtr2 / kt) - meff * gammat * vtr2 / kt;
            shear[2] =
                (fn / fs) * (shear[2] + meff * gammat * vtr3 / kt) - meff * gammat * vtr3 / kt;
            fs1 *= fn / fs;
            fs2 *= fn / fs;
            fs3 *= fn / fs;
          } else
            fs1 = fs2 = fs3 = 0.0;
        }

        // forces & torques

        fx = delx * ccel + fs1;
        fy = dely * ccel + fs2;
        fz = delz * ccel + fs3;
        f[i][0] += fx;
        f[i][1] += fy;
        f[i][2] += fz;

        tor1 = rinv * (dely * fs3 - delz * fs2);
        tor2 = rinv * (delz * fs1 - delx * fs3);
        tor3 = rinv * (delx * fs2 - dely * fs1);
        torque[i][0] -= radi * tor1;
        torque[i][1] -= radi * tor2;
        torque[i][2] -= radi * tor3;

        if (newton_pair || j < nlocal) {
          f[j][0] -= fx;
          f[j][1] -= fy;
          f[j][2] -= fz;
          torque[j][0] -= radj * tor1;
          torque[j][1] -= radj * tor2;
          torque[j][2] -= radj * tor3;
        }

        if (evflag) ev_tally_xyz(i, j, nlocal, newton_pair, evdwl, 0.0, fx, fy, fz, delx, dely, delz);
      }
    }
  }

  if (COH) flush_well<UNIFORM>(nwell, eflag);
}

template void PairGranHookeHistoryGauss::eval<0, 0>(int);
template void PairGranHookeHistoryGauss::eval<1, 0>(int);
template void PairGranHookeHistoryGauss::eval<1, 1>(int);
template void PairGranHookeHistoryGauss::eval<1, 2>(int);

/* ----------------------------------------------------------------------
   the Gaussian well of the n pairs in the batch: forces (after the Coulomb
   limit of the contact loop, which uses the elastic + damping normal force
   only), energy and virial
------------------------------------------------------------------------- */

template <int UNIFORM> void PairGranHookeHistoryGauss::flush_well(int n, int eflag)
{
  if (n == 0) return;
  WellBatch::Slots w = well.slots();
  // UNIFORM 2: rc = ri + rj - sigma in the fill's order of operations, the same bits
  if (UNIFORM == 2)
    GaussWellKernel::evaluate_equal(n, w.dx, w.dy, w.dz,
                                    (radius_equal + radius_equal) - well_par.sigma,
                                    well_par.inv_sig2, well_par.coef_f, w.fpair, w.g);
  else if (UNIFORM)
    GaussWellKernel::evaluate_uniform(n, w.dx, w.dy, w.dz, w.rc, well_par.inv_sig2,
                                      well_par.coef_f, w.fpair, w.g);
  else
    GaussWellKernel::evaluate(n, w.rsq, w.rc, w.inv_sig2, w.coef_f, w.fpair, w.g);

  // atom->f is one block of 3 nmax doubles (memory->create): f0 + 3 i rather than f[i], one
  // dependent load less per atom
  double *const f0 = atom->f[0];
  const int nlocal = atom->nlocal;
  const int newton_pair = force->newton_pair;
  const CohParam *const cpar = cohpar.data();
  for (int k = 0; k < n; k++) {
    const int i = pair_i(w.ij[k]);
    const int j = pair_j(w.ij[k]);
    const double fx = w.dx[k] * w.fpair[k];
    const double fy = w.dy[k] * w.fpair[k];
    const double fz = w.dz[k] * w.fpair[k];
    double *const fi = f0 + 3 * (size_t) i;
    fi[0] += fx;
    fi[1] += fy;
    fi[2] += fz;
    if (newton_pair || j < nlocal) {
      double *const fj = f0 + 3 * (size_t) j;
      fj[0] -= fx;
      fj[1] -= fy;
      fj[2] -= fz;
    }
  }
  if (!evflag) return;

  // per-atom tallies: LAMMPS' own bookkeeping
  if (eflag_atom || vflag_atom || cvflag_atom) {
    for (int k = 0; k < n; k++) {
      const CohParam &cp = UNIFORM ? well_par : cpar[w.p[k]];
      const double evdwl = eflag ? -cp.a * w.g[k] - cp.offset : 0.0;
      const double fp = w.fpair[k];
      ev_tally_xyz(pair_i(w.ij[k]), pair_j(w.ij[k]), nlocal, newton_pair, evdwl, 0.0,
                   w.dx[k] * fp, w.dy[k] * fp, w.dz[k] * fp, w.dx[k], w.dy[k], w.dz[k]);
    }
    return;
  }

  // global energy and virial only, summed here (what ev_tally_xyz would add, without a call
  // per pair: a deck that turns gravity through equal-style variables, rather than with fix
  // gravity/rotating, makes LAMMPS ask for energy and virial on every step)
  double e = 0.0, v0 = 0.0, v1 = 0.0, v2 = 0.0, v3 = 0.0, v4 = 0.0, v5 = 0.0;
  for (int k = 0; k < n; k++) {
    const double wt =
        newton_pair ? 1.0 : 0.5 * ((pair_i(w.ij[k]) < nlocal) + (pair_j(w.ij[k]) < nlocal));
    const CohParam &cp = UNIFORM ? well_par : cpar[w.p[k]];
    e += wt * (-cp.a * w.g[k] - cp.offset);
    const double fp = wt * w.fpair[k];
    const double dx = w.dx[k], dy = w.dy[k], dz = w.dz[k];
    v0 += dx * dx * fp;
    v1 += dy * dy * fp;
    v2 += dz * dz * fp;
    v3 += dx * dy * fp;
    v4 += dx * dz * fp;
    v5 += dy * dz * fp;
  }
  if (eflag_global) eng_vdwl += e;
  if (vflag_global) {
    virial[0] += v0;
    virial[1] += v1;
    virial[2] += v2;
    virial[3] += v3;
    virial[4] += v4;
    virial[5] += v5;
  }
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::WellBatch::grow(int m)
{
  ij.resize(m);
  p.resize(m);
  for (auto *v : {&dx, &dy, &dz, &rsq, &rc, &inv_sig2, &coef_f, &fpair, &g}) v->resize(m);
}

PairGranHookeHistoryGauss::WellBatch::Slots PairGranHookeHistoryGauss::WellBatch::slots()
{
  return {ij.data(),  p.data(),   dx.data(),       dy.data(),
          dz.data(),  rsq.data(), rc.data(),       inv_sig2.data(), coef_f.data(),
          fpair.data(), g.data()};
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::allocate()
{
  allocated = 1;
  const int n = atom->ntypes;

  memory->create(setflag, n + 1, n + 1, "pair:setflag");
  for (int i = 1; i <= n; i++)
    for (int j = i; j <= n; j++) setflag[i][j] = 0;

  memory->create(cutsq, n + 1, n + 1, "pair:cutsq");

  onerad_dynamic = new double[n + 1];
  onerad_frozen = new double[n + 1];
  maxrad_dynamic = new double[n + 1];
  maxrad_frozen = new double[n + 1];
  for (int i = 0; i <= n; i++)
    onerad_dynamic[i] = onerad_frozen[i] = maxrad_dynamic[i] = maxrad_frozen[i] = 0.0;

  tables.allocate(memory, n);
  memory->create(cohesive, n + 1, n + 1, "pair:cohesive");
  for (int i = 0; i <= n; i++)
    for (int j = 0; j <= n; j++) cohesive[i][j] = 0;
}

/* ----------------------------------------------------------------------
   pair_style gran/hooke/history/gauss kn kt gamman gammat xmu dampflag
              [cutoff_extra k] [limit_damping]
------------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::settings(int narg, char **arg)
{
  if (narg < 6)
    error->all(FLERR,
               "Pair style {} needs: kn kt gamman gammat xmu dampflag [cutoff_extra k] "
               "[limit_damping] (got {} arguments)",
               STYLE, narg);

  kn = utils::numeric(FLERR, arg[0], false, lmp);
  if (strcmp(arg[1], "NULL") == 0)
    kt = kn * 2.0 / 7.0;
  else
    kt = utils::numeric(FLERR, arg[1], false, lmp);

  gamman = utils::numeric(FLERR, arg[2], false, lmp);
  if (strcmp(arg[3], "NULL") == 0)
    gammat = 0.5 * gamman;
  else
    gammat = utils::numeric(FLERR, arg[3], false, lmp);

  xmu = utils::numeric(FLERR, arg[4], false, lmp);
  dampflag = utils::inumeric(FLERR, arg[5], false, lmp);
  if (dampflag == 0) gammat = 0.0;

  limit_damping = 0;
  double cut_new = cut_extra_global;
  int iarg = 6;
  while (iarg < narg) {
    if (strcmp(arg[iarg], "limit_damping") == 0) {
      limit_damping = 1;
      iarg += 1;
    } else if (strcmp(arg[iarg], "cutoff_extra") == 0) {
      if (iarg + 2 > narg) utils::missing_cmd_args(FLERR, "pair_style gran/hooke/history/gauss cutoff_extra", error);
      cut_new = utils::numeric(FLERR, arg[iarg + 1], false, lmp);
      if (cut_new <= 0.0)
        error->all(FLERR, "Pair style {}: cutoff_extra must be > 0 (in units of sigma), got {}",
                   STYLE, cut_new);
      iarg += 2;
    } else
      error->all(FLERR,
                 "Pair style {}: unknown argument {} (usage: pair_style {} kn kt gamman gammat "
                 "xmu dampflag [cutoff_extra k] [limit_damping])",
                 STYLE, arg[iarg], STYLE);
  }

  if (kn < 0.0 || kt < 0.0 || gamman < 0.0 || gammat < 0.0)
    error->all(FLERR, "Pair style {}: kn, kt, gamman, gammat must be >= 0", STYLE);
  if (xmu < 0.0 || xmu > 10000.0)
    error->all(FLERR, "Pair style {}: xmu must be in [0, 10000], got {}", STYLE, xmu);
  if (dampflag < 0 || dampflag > 1)
    error->all(FLERR, "Pair style {}: dampflag must be 0 or 1, got {}", STYLE, dampflag);
  if (kt == 0.0 && gammat > 0.0)
    error->all(FLERR, "Pair style {}: kt = 0 with tangential damping divides by kt", STYLE);

  // a new global cutoff resets the explicitly set ones, as lj/cut does
  if (allocated && cut_new != cut_extra_global)
    tables.reset_cut_extra(atom->ntypes, setflag, cut_new);
  cut_extra_global = cut_new;
}

/* ----------------------------------------------------------------------
   pair_coeff I J A sigma [cutoff_extra]
------------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::coeff(int narg, char **arg)
{
  if (!allocated) allocate();
  tables.coeff(lmp, STYLE, narg, arg, cut_extra_global, setflag);
}

/* ----------------------------------------------------------------------
   the FixNeighHistory we read through our own declaration: make sure the
   object behind the pointer looks like one before trusting its members
------------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::check_history_fix(const char *when)
{
  Fix *ifix = fix_history;
  if (!ifix || !ifix->style || strncmp(ifix->style, "NEIGH_HISTORY", 13) != 0)
    error->all(FLERR, "Pair {}: fix {} is not a NEIGH_HISTORY fix ({})", STYLE, id_history, when);
  if (fix_history->get_dnum() != size_history)
    error->all(FLERR,
               "Pair {}: fix {} stores {} values per contact, expected {}: this LAMMPS' "
               "FixNeighHistory layout differs from 22 Jul 2025 (rebuild the plugin)",
               STYLE, id_history, fix_history->get_dnum(), size_history);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::init_style()
{
  if (!atom->radius_flag || !atom->rmass_flag || !atom->omega_flag || !atom->torque_flag)
    error->all(FLERR, "Pair {} requires atom attributes radius, rmass, omega, torque "
               "(atom_style sphere)", STYLE);
  if (comm->ghost_velocity == 0)
    error->all(FLERR, "Pair {} requires ghost atoms store velocity (comm_modify vel yes)", STYLE);

  // plain half list with history: cut from init_one() (contact + cohesive reach)
  neighbor->add_request(this, NeighConst::REQ_HISTORY);

  dt = update->dt;
  any_cohesive = 0;
  uniform_stale = 1;
  cohpar.assign((size_t) (atom->ntypes + 1) * (atom->ntypes + 1), CohParam());

  // first init: create the history fix in place of the placeholder
  if (fix_history == nullptr) {
    auto cmd = fmt::format("{} all NEIGH_HISTORY {}", id_history, size_history);
    Fix *ifix = modify->replace_fix(id_dummy, cmd, 1);
    fix_history = static_cast<FixNeighHistory *>(ifix);
    check_history_fix("at creation");
    // a fresh FixNeighHistory has these members zeroed / set by its constructor
    if (fix_history->pair != nullptr || fix_history->firstflag != nullptr ||
        fix_history->firstvalue != nullptr || fix_history->use_bit_flag != 1)
      error->all(FLERR,
                 "Pair {}: fix {} does not have the FixNeighHistory layout of LAMMPS 22 Jul 2025 "
                 "this plugin was written for",
                 STYLE, id_history);
    fix_history->pair = this;
  }

  // fix freeze: meff of a frozen/mobile pair is the mobile mass

  auto freezes = modify->get_fix_by_style("^freeze");
  freeze_group_bit = freezes.empty() ? 0 : freezes.front()->groupbit;

  for (const auto &ifix : modify->get_fix_list())
    if (ifix->rigid_flag)
      error->all(FLERR, "Pair {} does not support rigid bodies (fix {}): use gran/hooke/history",
                 STYLE, ifix->style);

  // largest radii per type, dynamic and frozen, including future fix pour/deposit grains

  const int ntypes = atom->ntypes;
  for (int i = 1; i <= ntypes; i++) onerad_dynamic[i] = onerad_frozen[i] = 0.0;
  for (const char *style : {"^pour", "^deposit"}) {
    for (auto *ifix : modify->get_fix_by_style(style)) {
      for (int itype = 1; itype <= ntypes; itype++) {
        int dim = itype;
        auto *rad = (double *) ifix->extract("radius", dim);
        if (rad) onerad_dynamic[itype] = MAX(onerad_dynamic[itype], *rad);
      }
    }
  }

  double *radius = atom->radius;
  int *mask = atom->mask;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++)
    if (mask[i] & freeze_group_bit)
      onerad_frozen[type[i]] = MAX(onerad_frozen[type[i]], radius[i]);
    else
      onerad_dynamic[type[i]] = MAX(onerad_dynamic[type[i]], radius[i]);

  MPI_Allreduce(&onerad_dynamic[1], &maxrad_dynamic[1], ntypes, MPI_DOUBLE, MPI_MAX, world);
  MPI_Allreduce(&onerad_frozen[1], &maxrad_frozen[1], ntypes, MPI_DOUBLE, MPI_MAX, world);

  // the history fix (also after a restart re-created it)
  int ifix = modify->find_fix(id_history);
  if (ifix < 0) error->all(FLERR, "Pair {}: could not find fix neigh history ID {}", STYLE, id_history);
  fix_history = static_cast<FixNeighHistory *>(modify->fix[ifix]);
  check_history_fix("at init");
  if (fix_history->pair != this)
    error->all(FLERR, "Pair {}: fix {} belongs to another pair style", STYLE, id_history);
}

/* ----------------------------------------------------------------------
   plain lists are cut at the radii seen at init: an atom that grew since
   would silently lose contacts or cohesive partners
------------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::check_radii()
{
  double *radius = atom->radius;
  int *type = atom->type;
  const int nlocal = atom->nlocal;
  for (int i = 0; i < nlocal; i++) {
    const double rmax = MAX(maxrad_dynamic[type[i]], maxrad_frozen[type[i]]);
    if (radius[i] > rmax * (1.0 + 1.0e-12))
      error->one(FLERR,
                 "Pair {}: atom radius {} of type {} exceeds {} used to size the neighbour "
                 "list; start a new run after changing radii",
                 STYLE, radius[i], type[i], rmax);
  }
}

/* ---------------------------------------------------------------------- */

double PairGranHookeHistoryGauss::init_one(int i, int j)
{
  if (!allocated) allocate();

  tables.mix_and_derive(this, offset_flag, i, j, setflag);
  const GaussWellTables &t = tables;
  cohesive[i][j] = cohesive[j][i] = (t.a[i][j] > 0.0) ? 1 : 0;
  any_cohesive |= cohesive[i][j];
  // beyond 26 sigma the well is below exp(-676) A, and the batch's exp() is exact down to
  // exp(-708) only
  if (cohesive[i][j] && t.cut_extra[i][j] > CUT_EXTRA_MAX)
    error->all(FLERR, "Pair {}: cutoff_extra must be <= {} (in units of sigma), got {}", STYLE,
               CUT_EXTRA_MAX, t.cut_extra[i][j]);

  // flat copy for compute(); reach 0 where A = 0 so those pairs stop at contact
  CohParam cp;
  cp.coh = cohesive[i][j];
  cp.reach = cohesive[i][j] ? t.reach[i][j] : 0.0;
  cp.sigma = t.sigma[i][j];
  cp.inv_sig2 = t.inv_sig2[i][j];
  cp.coef_f = t.coef_f[i][j];
  cp.a = t.a[i][j];
  cp.offset = t.offset[i][j];
  const int ntp = atom->ntypes + 1;
  if (cohpar.size() != (size_t) ntp * ntp) cohpar.assign((size_t) ntp * ntp, CohParam());
  cohpar[i * ntp + j] = cp;
  cohpar[j * ntp + i] = cp;

  // contact range as gran/hooke/history: dynamic/dynamic and dynamic/frozen, not frozen/frozen
  double cutoff = maxrad_dynamic[i] + maxrad_dynamic[j];
  cutoff = MAX(cutoff, maxrad_frozen[i] + maxrad_dynamic[j]);
  cutoff = MAX(cutoff, maxrad_dynamic[i] + maxrad_frozen[j]);

  // plus the cohesive reach beyond contact (only where A > 0, so A = 0 keeps gran's list)
  if (cohesive[i][j] && t.reach[i][j] > 0.0) cutoff += t.reach[i][j];
  return cutoff;
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::write_restart(FILE *fp)
{
  write_restart_settings(fp);
  tables.write_restart(fp, atom->ntypes, setflag);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::read_restart(FILE *fp)
{
  read_restart_settings(fp);
  allocate();
  tables.read_restart(fp, atom->ntypes, comm->me, world, error, setflag);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::write_restart_settings(FILE *fp)
{
  fwrite(&kn, sizeof(double), 1, fp);
  fwrite(&kt, sizeof(double), 1, fp);
  fwrite(&gamman, sizeof(double), 1, fp);
  fwrite(&gammat, sizeof(double), 1, fp);
  fwrite(&xmu, sizeof(double), 1, fp);
  fwrite(&dampflag, sizeof(int), 1, fp);
  fwrite(&limit_damping, sizeof(int), 1, fp);
  fwrite(&cut_extra_global, sizeof(double), 1, fp);
  fwrite(&offset_flag, sizeof(int), 1, fp);
  fwrite(&mix_flag, sizeof(int), 1, fp);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::read_restart_settings(FILE *fp)
{
  if (comm->me == 0) {
    utils::sfread(FLERR, &kn, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &kt, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &gamman, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &gammat, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &xmu, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &dampflag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &limit_damping, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &cut_extra_global, sizeof(double), 1, fp, nullptr, error);
    utils::sfread(FLERR, &offset_flag, sizeof(int), 1, fp, nullptr, error);
    utils::sfread(FLERR, &mix_flag, sizeof(int), 1, fp, nullptr, error);
  }
  MPI_Bcast(&kn, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&kt, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&gamman, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&gammat, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&xmu, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&dampflag, 1, MPI_INT, 0, world);
  MPI_Bcast(&limit_damping, 1, MPI_INT, 0, world);
  MPI_Bcast(&cut_extra_global, 1, MPI_DOUBLE, 0, world);
  MPI_Bcast(&offset_flag, 1, MPI_INT, 0, world);
  MPI_Bcast(&mix_flag, 1, MPI_INT, 0, world);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::write_data(FILE *fp)
{
  tables.write_data(fp, atom->ntypes);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::write_data_all(FILE *fp)
{
  tables.write_data_all(fp, atom->ntypes);
}

/* ---------------------------------------------------------------------- */

void PairGranHookeHistoryGauss::reset_dt()
{
  dt = update->dt;
}

/* ---------------------------------------------------------------------- */

double PairGranHookeHistoryGauss::memory_usage()
{
  return (double) well.capacity() * (3 * sizeof(int) + 9 * sizeof(double));
}

/* ----------------------------------------------------------------------
   force (fforce: force on i = del * fforce) and energy of one pair:
   contact as gran/hooke/history::single() (normal part, shear from the
   stored history, svector = fs1 fs2 fs3 fs vn1 vn2 vn3 vt1 vt2 vt3) plus
   the Gaussian cohesion, computed exactly (no table)
------------------------------------------------------------------------- */

double PairGranHookeHistoryGauss::single(int i, int j, int itype, int jtype, double rsq,
                                         double /*factor_coul*/, double /*factor_lj*/,
                                         double &fforce)
{
  double *radius = atom->radius;
  const double radi = radius[i];
  const double radj = radius[j];
  const double radsum = radi + radj;

  fforce = 0.0;
  for (int m = 0; m < single_extra; m++) svector[m] = 0.0;

  // cohesion
  double eng = 0.0, fcoh = 0.0;
  if (cohesive[itype][jtype]) {
    const GaussWellTables &t = tables;
    const double cut = radsum + t.reach[itype][jtype];
    if (rsq < cut * cut) {
      const double r = sqrt(rsq);
      const double dr = r - (radsum - t.sigma[itype][jtype]);
      const double g = exp(-dr * dr * t.inv_sig2[itype][jtype]);
      fcoh = -t.coef_f[itype][jtype] * dr * g / r;
      eng = -t.a[itype][jtype] * g - t.offset[itype][jtype];
    }
  }

  if (rsq >= radsum * radsum) {
    fforce = fcoh;
    return eng;
  }

  const double r = sqrt(rsq);
  const double rinv = 1.0 / r;
  const double rsqinv = 1.0 / rsq;

  // relative translational velocity

  double **v = atom->v;
  const double vr1 = v[i][0] - v[j][0];
  const double vr2 = v[i][1] - v[j][1];
  const double vr3 = v[i][2] - v[j][2];

  // normal component

  double **x = atom->x;
  const double delx = x[i][0] - x[j][0];
  const double dely = x[i][1] - x[j][1];
  const double delz = x[i][2] - x[j][2];

  const double vnnr = vr1 * delx + vr2 * dely + vr3 * delz;
  const double vn1 = delx * vnnr * rsqinv;
  const double vn2 = dely * vnnr * rsqinv;
  const double vn3 = delz * vnnr * rsqinv;

  // tangential component

  const double vt1 = vr1 - vn1;
  const double vt2 = vr2 - vn2;
  const double vt3 = vr3 - vn3;

  // relative rotational velocity

  double **omega = atom->omega;
  const double wr1 = (radi * omega[i][0] + radj * omega[j][0]) * rinv;
  const double wr2 = (radi * omega[i][1] + radj * omega[j][1]) * rinv;
  const double wr3 = (radi * omega[i][2] + radj * omega[j][2]) * rinv;

  double *rmass = atom->rmass;
  int *mask = atom->mask;
  const double mi = rmass[i];
  const double mj = rmass[j];
  double meff = mi * mj / (mi + mj);
  if (mask[i] & freeze_group_bit) meff = mj;
  if (mask[j] & freeze_group_bit) meff = mi;

  // normal forces = Hookian contact + normal velocity damping

  const double damp = meff * gamman * vnnr * rsqinv;
  double ccel = kn * (radsum - r) * rinv - damp;
  if (limit_damping && (ccel < 0.0)) ccel = 0.0;

  // relative velocities

  const double vtr1 = vt1 - (delz * wr2 - dely * wr3);
  const double vtr2 = vt2 - (delx * wr3 - delz * wr1);
  const double vtr3 = vt3 - (dely * wr1 - delx * wr2);

  // shear history: search the neighbours of i for j, starting after the previous hit

  const int jnum = list->numneigh[i];
  const int *jlist = list->firstneigh[i];
  const double *allshear = fix_history->firstvalue[i];

  for (int jj = 0; jj < jnum; jj++) {
    neighprev++;
    if (neighprev >= jnum) neighprev = 0;
    if ((jlist[neighprev] & NEIGHMASK) == j) break;
  }

  const double *shear = &allshear[3 * neighprev];
  const double shrmag = sqrt(shear[0] * shear[0] + shear[1] * shear[1] + shear[2] * shear[2]);

  // tangential forces = shear + tangential velocity damping

  double fs1 = -(kt * shear[0] + meff * gammat * vtr1);
  double fs2 = -(kt * shear[1] + meff * gammat * vtr2);
  double fs3 = -(kt * shear[2] + meff * gammat * vtr3);

  // rescale frictional forces if needed (Coulomb on the contact normal force only)

  double fs = sqrt(fs1 * fs1 + fs2 * fs2 + fs3 * fs3);
  const double fn = xmu * fabs(ccel * r);

  if (fs > fn) {
    if (shrmag != 0.0) {
      fs1 *= fn / fs;
      fs2 *= fn / fs;
      fs3 *= fn / fs;
      fs *= fn / fs;
    } else
      fs1 = fs2 = fs3 = fs = 0.0;
  }

  fforce = ccel + fcoh;

  svector[0] = fs1;
  svector[1] = fs2;
  svector[2] = fs3;
  svector[3] = fs;
  svector[4] = vn1;
  svector[5] = vn2;
  svector[6] = vn3;
  svector[7] = vt1;
  svector[8] = vt2;
  svector[9] = vt3;

  return eng;
}
