/* -*- c++ -*- -------------------------------------------------------------
   drumlmp: the per-type-pair tables of the Gaussian well (A, sigma, cutoff_extra) that
   pair gauss/cohesion and pair gran/hooke/history/gauss share: restart and data-file I/O,
   written once here so that both styles store and read them the same way.
------------------------------------------------------------------------- */

#ifndef DRUMLMP_GAUSS_WELL_TABLES_H
#define DRUMLMP_GAUSS_WELL_TABLES_H

#include "error.h"
#include "utils.h"

#include <cstdio>
#include <mpi.h>

namespace LAMMPS_NS {
namespace GaussWellTables {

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
