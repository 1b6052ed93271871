/* -*- c++ -*- -------------------------------------------------------------
   drumlmp: the per-type-pair tables of the Gaussian well (A, sigma, cutoff_extra) that
   pair gauss/cohesion and pair gran/hooke/history/gauss share: pair_coeff parsing, mixing
   and the derived constants, restart and data-file I/O, written once here so that both
   styles read, check, derive and store them the same way.
------------------------------------------------------------------------- */

#ifndef DRUMLMP_GAUSS_WELL_TABLES_H
#define DRUMLMP_GAUSS_WELL_TABLES_H

#include "atom.h"
#include "error.h"
#include "lammps.h"
#include "pair.h"
#include "utils.h"

#include <cmath>
#include <cstdio>
#include <mpi.h>

namespace LAMMPS_NS {
namespace GaussWellTables {

  // pair_coeff I J A sigma [cutoff_extra]: checked, then set for every i <= j of the ranges
  inline void coeff(LAMMPS *lmp, const char *style, int narg, char **arg,
                    double cut_extra_default, int **setflag, double **a, double **sigma,
                    double **cut_extra)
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

  // init_one() (offset_flag: pair_modify shift): mix an unset pair from i,i and j,j (the
  // pair's mix rule for A and sigma, the larger cutoff_extra), derive its constants, and
  // mirror everything to j,i
  inline void mix_and_derive(Pair *pair, int offset_flag, int i, int j, int **setflag,
                             double **a, double **sigma, double **cut_extra, double **reach,
                             double **coef_f, double **inv_sig2, double **offset)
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

  // For i <= j: setflag, then (if set) A, sigma, cutoff_extra.
  inline void write_restart(FILE *fp, int ntypes, int **setflag, double **a, double **sigma,
                            double **cut_extra)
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

  // Rank 0 reads, everybody receives (the tables must be allocated already).
  inline void read_restart(FILE *fp, int ntypes, int me, MPI_Comm world, Error *error,
                           int **setflag, double **a, double **sigma, double **cut_extra)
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

  // "PairCoeffs" section of write_data: one line per type.
  inline void write_data(FILE *fp, int ntypes, double **a, double **sigma, double **cut_extra)
  {
    for (int i = 1; i <= ntypes; i++)
      fprintf(fp, "%d %.15g %.15g %.15g\n", i, a[i][i], sigma[i][i], cut_extra[i][i]);
  }

  // "PairIJ Coeffs" section: one line per pair i <= j.
  inline void write_data_all(FILE *fp, int ntypes, double **a, double **sigma,
                             double **cut_extra)
  {
    for (int i = 1; i <= ntypes; i++)
      for (int j = i; j <= ntypes; j++)
        fprintf(fp, "%d %d %.15g %.15g %.15g\n", i, j, a[i][j], sigma[i][j], cut_extra[i][j]);
  }

}    // namespace GaussWellTables
}    // namespace LAMMPS_NS

#endif
