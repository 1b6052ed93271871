/* -*- c++ -*- ----------------------------------------------------------
   drumlmp: pair style gran/hooke/history/gauss

   One pair style, one neighbour list, one loop: the Hookean
   spring-dashpot contact with tangential history of LAMMPS'
   gran/hooke/history (Silbert et al. 2001; same force law, same Coulomb
   truncation on the elastic + damping normal force, same treatment of
   frozen partners and torques) plus the Gaussian cohesion of Brewster,
   Grest & Levine, PRE 79, 011305 (2009), Eqs. 3-4:

     U(r) = -A exp(-(r - rc)^2 / sigma^2),   rc = ri + rj - sigma

   cut at rc + k sigma (k = cutoff_extra, default 3).  The Coulomb limit
   |Ft| <= mu |Fn| uses the elastic + damping normal force only, exactly
   as hybrid/overlay gran/hooke/history + gauss/cohesion does.

     pair_style gran/hooke/history/gauss kn kt gamman gammat xmu dampflag
                [cutoff_extra k] [limit_damping]
     pair_coeff I J A sigma [k]

   Contact history is kept by LAMMPS' own FixNeighHistory (declared in
   fix_neigh_history_abi.h, the wheel ships no header for it).
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_GRAN_HOOKE_HISTORY_GAUSS_H
#define LMP_PAIR_GRAN_HOOKE_HISTORY_GAUSS_H

#include "gauss_well_tables.h"
#include "pair.h"

#include <cstdint>
#include <string>
#include <vector>

namespace LAMMPS_NS {

class PairGranHookeHistoryGauss : public Pair {
 public:
  PairGranHookeHistoryGauss(class LAMMPS *);
  ~PairGranHookeHistoryGauss() override;

  void compute(int, int) override;
  void settings(int, char **) override;
  void coeff(int, char **) override;
  void init_style() override;
  double init_one(int, int) override;
  double single(int, int, int, int, double, double, double, double &) override;

  void write_restart(FILE *) override;
  void read_restart(FILE *) override;
  void write_restart_settings(FILE *) override;
  void read_restart_settings(FILE *) override;
  void write_data(FILE *) override;
  void write_data_all(FILE *) override;
  void reset_dt() override;
  double memory_usage() override;

 protected:
  // contact (as gran/hooke/history)
  double kn, kt, gamman, gammat, xmu;
  int dampflag, limit_damping;
  double dt;
  int freeze_group_bit;
  int neighprev;
  int size_history;

  class FixNeighHistory *fix_history;
  class Fix *fix_dummy;
  std::string id_history, id_dummy;

  double *onerad_dynamic, *onerad_frozen;
  double *maxrad_dynamic, *maxrad_frozen;

  // cohesion (as gauss/cohesion)
  double cut_extra_global;
  GaussWellTables tables;    // A, sigma, cutoff_extra and the derived constants per type pair
  int **cohesive;            // 1 if A > 0 for this type pair

  // per type pair, flat (ntypes+1)^2, for the inner loop
  struct CohParam {
    double reach = 0.0, sigma = 1.0, inv_sig2 = 1.0, coef_f = 0.0, a = 0.0, offset = 0.0;
    int coh = 0;
  };
  std::vector<CohParam> cohpar;
  int any_cohesive;    // some type pair has A > 0
  // every cohesive type pair has the same well (the usual drum: grains and wall alike): the
  // batch then keeps five words per pair instead of nine (ij, dx, dy, dz, rc), the constants
  // stay scalars
  int uniform_well;
  int uniform_stale;    // set by init_style(), resolved by compute() after every init_one()
  CohParam well_par;    // the shared constants when uniform_well
  void resolve_uniform();
  // every atom, owned and ghost, has the same radius (the paper's monodisperse drum): with one
  // well, rc = ri + rj - sigma is then one number and the batch keeps four words per pair
  double radius_equal;    // that radius
  int equal_radii();

  // pairs inside the well, collected by the contact loop and evaluated in batches of about
  // CHUNK (in cache) by gauss_well_kernel.h; structure of arrays, so the kernel vectorises
  struct WellBatch {
#ifndef DRUMLMP_WELL_CHUNK
#define DRUMLMP_WELL_CHUNK 1024    // a test build sets it small, to cross many batch ends
#endif
    static constexpr int CHUNK = DRUMLMP_WELL_CHUNK;
    // i and j in one word (pack_pair): one store per listed pair instead of two
    std::vector<uint64_t> ij;
    std::vector<int> p;    // p: type-pair index into cohpar
    std::vector<double> dx, dy, dz, rsq, rc, inv_sig2, coef_f, fpair, g;
    struct Slots {
      uint64_t *ij;
      int *p;
      double *dx, *dy, *dz, *rsq, *rc, *inv_sig2, *coef_f, *fpair, *g;
    };
    int capacity() const { return (int) ij.size(); }
    void grow(int m);
    Slots slots();
  };
  WellBatch well;

  // UNIFORM: 0 constants per pair, 1 one well, 2 one well and equal radii (rc not stored)
  template <int COH, int UNIFORM> void eval(int eflag);
  template <int UNIFORM> void flush_well(int n, int eflag);
  static uint64_t pack_pair(int i, int j)
  {
    return uint64_t(uint32_t(i)) | (uint64_t(uint32_t(j)) << 32);
  }
  static int pair_i(uint64_t ij) { return int(uint32_t(ij)); }
  static int pair_j(uint64_t ij) { return int(uint32_t(ij >> 32)); }

  void allocate();
  void check_radii();
  void check_history_fix(const char *when);
};

}    // namespace LAMMPS_NS

#endif
