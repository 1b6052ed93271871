/* -*- c++ -*- -------------------------------------------------------------
   drumlmp: the per-type-pair tables of the Gaussian well that pair
   gauss/cohesion and pair gran/hooke/history/gauss share, declared once:
   the three read from pair_coeff (A, sigma, cutoff_extra) and the four
   derived from them in init_one() (reach, 2 A / sigma^2, 1 / sigma^2,
   the shift), with their allocation, pair_coeff parsing, mixing and
   mirroring, restart and data-file I/O, so that both styles read, check,
   derive and store them the same way.

   Each table is (ntypes + 1)^2, indexed [itype][jtype] as LAMMPS' own
   per-type-pair arrays; setflag stays the Pair's (Pair::init() reads it).
------------------------------------------------------------------------- */

#ifndef DRUMLMP_GAUSS_WELL_TABLES_H
#define DRUMLMP_GAUSS_WELL_TABLES_H

#include "atom.h"
#include "error.h"
#include "lammps.h"
#include "memory.h"
#include "pair.h"
#include "utils.h"

#include <cmath>
#include <cstdio>
#include <mpi.h>

namespace LAMMPS_NS {

struct GaussWellTables {
  double **a = nullptr;            // well depth A (energy)
  double **sigma = nullptr;        // well width sigma (distance)
  double **cut_extra = nullptr;    // range beyond rc in units of sigma, per pair
  double **reach = nullptr;        // (cut_extra - 1) * sigma: range beyond contact ri + rj
  double **coef_f = nullptr;       // 2 A / sigma^2
  double **inv_sig2 = nullptr;     // 1 / sigma^2
  double **offset = nullptr;       // energy at the cutoff (pair_modify shift yes)

  // the seven tables for types 1..ntypes (row and column 0 unused), every entry 0
  void allocate(Memory *memory, int ntypes)
  {
    const int np1 = ntypes + 1;
    memory->create(a, np1, np1, "pair:a");
    memory->create(sigma, np1, np1, "pair:sigma");
    memory->create(cut_extra, np1, np1, "pair:cut_extra");
    memory->create(reach, np1, np1, "pair:reach");
    memory->create(coef_f, np1, np1, "pair:coef_f");
    memory->create(inv_sig2, np1, np1, "pair:inv_sig2");
    memory->create(offset, np1, np1, "pair:offset");
    for (int i = 0; i < np1; i++)
      for (int j = 0; j < np1; j++) {
        a[i][j] = sigma[i][j] = cut_extra[i][j] = reach[i][j] = 0.0;
        coef_f[i][j] = inv_sig2[i][j] = offset[i][j] = 0.0;
      }
  }

  // frees what allocate() created (the pointers become nullptr)
  void destroy(Memory *memory)
  {
    memory->destroy(a);
    memory->destroy(sigma);
    memory->destroy(cut_extra);
    memory->destroy(reach);
    memory->destroy(coef_f);
    memory->destroy(inv_sig2);
    memory->destroy(offset);
  }

  // pair_coeff I J A sigma [cutoff_extra]: checked, then set for every i <= j of the ranges
  void coeff(LAMMPS *lmp, const char *style, int narg, char **arg, double cut_extra_default,
             int **setflag)
  {
    Error *error = lmp->error;
    if (narg < 4 || narg > 5)
      error->all(FLERR,
                 "Pair coeff {} needs: pair_coeff I J A sigma [cutoff_extra] (got {} arguments)",
                 style, narg);

    int ilo, ihi, jlo, jhi;
    utils::bounds(FLERR, arg[0], 1, lmp->atom->ntypes, ilo, ihi, error);
    utils::bounds(FLERR, arg[1], 1, lmp->atom->ntypes, jlo, jhi, error);

    const double a_one = utils::numeric(FLERR, arg[2], false, lmp);
    const double sigma_one = utils::numeric(FLERR, arg[3], false, lmp);
    const double cut_one =
        (narg == 5) ? utils::numeric(FLERR, arg[4], false, lmp) : cut_extra_default;

    if (a_one < 0.0) error->all(FLERR, "Pair coeff {}: A must be >= 0, got {}", style, a_one);
    if (sigma_one <= 0.0)
      error->all(FLERR, "Pair coeff {}: sigma must be > 0, got {}", style, sigma_one);
    if (cut_one <= 0.0)
      error->all(FLERR, "Pair coeff {}: cutoff_extra must be > 0, got {}", style, cut_one);

    int count = 0;
    for (int i = ilo; i <= ihi; i++)
      for (int j = (jlo > i ? jlo : i); j <= jhi; j++) {
        a[i][j] = a_one;
        sigma[i][j] = sigma_one;
        cut_extra[i][j] = cut_one;
        setflag[i][j] = 1;
        count++;
      }
    if (count == 0) error->all(FLERR, "Incorrect args for pair coefficients (no type pair set)");
  }

  // a new global cutoff_extra in pair_style replaces the explicitly set ones, as lj/cut does
  void reset_cut_extra(int ntypes, int **setflag, double cut)
  {
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++)
        if (setflag[i][j]) cut_extra[i][j] = cut;
  }

  // init_one() (offset_flag: pair_modify shift): mix an unset pair from i,i and j,j (the
  // pair's mix rule for A and sigma, the larger cutoff_extra), derive its constants, and
  // mirror everything to j,i
  void mix_and_derive(Pair *pair, int offset_flag, int i, int j, int **setflag)
  {
    if (setflag[i][j] == 0) {
      a[i][j] = pair->mix_energy(a[i][i], a[j][j], sigma[i][i], sigma[j][j]);
      sigma[i][j] = pair->mix_distance(sigma[i][i], sigma[j][j]);
      cut_extra[i][j] = (cut_extra[i][i] > cut_extra[j][j]) ? cut_extra[i][i] : cut_extra[j][j];
    }
    const double s2 = sigma[i][j] * sigma[i][j];
    reach[i][j] = (cut_extra[i][j] - 1.0) * sigma[i][j];    // range beyond contact
    coef_f[i][j] = 2.0 * a[i][j] / s2;
    inv_sig2[i][j] = 1.0 / s2;
    offset[i][j] = offset_flag ? -a[i][j] * exp(-cut_extra[i][j] * cut_extra[i][j]) : 0.0;

    a[j][i] = a[i][j];
    sigma[j][i] = sigma[i][j];
    cut_extra[j][i] = cut_extra[i][j];
    reach[j][i] = reach[i][j];
    coef_f[j][i] = coef_f[i][j];
    inv_sig2[j][i] = inv_sig2[i][j];
    offset[j][i] = offset[i][j];
  }

  // restart file, after the style's settings: for i <= j, setflag, then (if set) A, sigma,
  // cutoff_extra (the derived tables are rebuilt by init_one())
  void write_restart(FILE *fp, int ntypes, int **setflag) const
  {
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++) {
        fwrite(&setflag[i][j], sizeof(int), 1, fp);
        if (setflag[i][j]) {
          fwrite(&a[i][j], sizeof(double), 1, fp);
          fwrite(&sigma[i][j], sizeof(double), 1, fp);
          fwrite(&cut_extra[i][j], sizeof(double), 1, fp);
        }
      }
  }

  // what write_restart() wrote: rank 0 reads, everybody receives (allocate() first)
  void read_restart(FILE *fp, int ntypes, int me, MPI_Comm world, Error *error, int **setflag)
  {
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++) {
        if (me == 0) utils::sfread(FLERR, &setflag[i][j], sizeof(int), 1, fp, nullptr, error);
        MPI_Bcast(&setflag[i][j], 1, MPI_INT, 0, world);
        if (setflag[i][j]) {
          if (me == 0) {
            utils::sfread(FLERR, &a[i][j], sizeof(double), 1, fp, nullptr, error);
            utils::sfread(FLERR, &sigma[i][j], sizeof(double), 1, fp, nullptr, error);
            utils::sfread(FLERR, &cut_extra[i][j], sizeof(double), 1, fp, nullptr, error);
          }
          MPI_Bcast(&a[i][j], 1, MPI_DOUBLE, 0, world);
          MPI_Bcast(&sigma[i][j], 1, MPI_DOUBLE, 0, world);
          MPI_Bcast(&cut_extra[i][j], 1, MPI_DOUBLE, 0, world);
        }
      }
  }

  // "PairCoeffs" section of write_data: one line per type
  void write_data(FILE *fp, int ntypes) const
  {
    for (int i = 1; i <= ntypes; i++)
      fprintf(fp, "%d %.15g %.15g %.15g\n", i, a[i][i], sigma[i][i], cut_extra[i][i]);
  }

  // "PairIJ Coeffs" section: one line per pair i <= j
  void write_data_all(FILE *fp, int ntypes) const
  {
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++)
        fprintf(fp, "%d %d %.15g %.15g %.15g\n", i, j, a[i][j], sigma[i][j], cut_extra[i][j]);
  }
};

}    // namespace LAMMPS_NS

#endif
