/* -*- c++ -*- ----------------------------------------------------------
   drumlmp: pair style gauss/cohesion

   Gaussian cohesion between spheres (Brewster, Grest & Levine,
   PRE 79, 011305 (2009), Eqs. 3-4):

     U(r) = -A exp(-(r - rc)^2 / sigma^2),   rc = ri + rj - sigma

   with ri, rj the per-atom radii, so the well minimum sits sigma inside
   contact and polydisperse packings work without per-type radii.  Meant
   to be overlaid on a granular contact style (hybrid/overlay).

   The reference style: no deck drumlmp renders uses it (cohesive decks
   use the fused gran/hooke/history/gauss).  It is the well alone, kept
   for single-pair checks of the closed forms (tests/test_plugin.py:
   single(), forces, pull-off, shift, 1 vs 2 MPI ranks), as the
   hybrid/overlay reference the fused style must reproduce
   (tests/test_fused_pair.py), for the pull-off probe of
   tests/test_stability.py, and for overlaying on other contact styles.
   It shares its tables with the fused style (gauss_well_tables.h).
------------------------------------------------------------------------- */

#ifndef LMP_PAIR_GAUSS_COHESION_H
#define LMP_PAIR_GAUSS_COHESION_H

#include "gauss_well_tables.h"
#include "pair.h"

namespace LAMMPS_NS {

class PairGaussCohesion : public Pair {
 public:
  PairGaussCohesion(class LAMMPS *);
  ~PairGaussCohesion() override;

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

  enum { LIST_PLAIN = 0, LIST_SIZE = 1 };

 protected:
  double cut_extra_global;    // range beyond rc in units of sigma (default 3)
  int list_mode;              // LIST_PLAIN or LIST_SIZE

  // A, sigma, cutoff_extra and the derived constants per type pair; reach is set to
  // -DBL_MAX where A = 0 so that compute() rejects those pairs before sqrt/exp
  GaussWellTables tables;

  double *maxrad;      // largest radius per type (incl. future fix pour/deposit)
  double maxrad_all;   // largest radius of any type

  void allocate();
  void set_max_radii();
  void check_radii();
};

}    // namespace LAMMPS_NS

#endif
