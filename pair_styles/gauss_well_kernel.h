/* -*- c++ -*- -------------------------------------------------------------
   drumlmp: the Gaussian well of Eqs. 3-4 over a batch of pairs

     r = sqrt(rsq),  dr = r - rc,  g = exp(-dr^2 / sigma^2),
     fpair = -(2 A / sigma^2) dr g / r     (force on i = del * fpair),
     energy = -A g - offset

   gran/hooke/history/gauss collects every pair inside the well's range into
   a batch (structure of arrays) and evaluates the batch in one loop with no
   branch and no table, which the compiler vectorises; evaluated inside the
   contact loop, each Gaussian sat on a chain of sqrt, division and exp
   behind an unpredictable branch.
------------------------------------------------------------------------- */

#ifndef DRUMLMP_GAUSS_WELL_KERNEL_H
#define DRUMLMP_GAUSS_WELL_KERNEL_H

namespace GaussWellKernel {

// n pairs: in rsq, rc (= ri + rj - sigma), inv_sig2, coef_f (= 2 A / sigma^2);
// out fpair and g (the Gaussian, for the energy)
void evaluate(int n, const double *rsq, const double *rc, const double *inv_sig2,
              const double *coef_f, double *fpair, double *g);

// the same for pairs sharing one well: the separations dx, dy, dz instead of rsq, the
// constants as scalars
void evaluate_uniform(int n, const double *dx, const double *dy, const double *dz,
                      const double *rc, double inv_sig2, double coef_f, double *fpair,
                      double *g);

// the same for pairs of equal radii as well: rc one number
void evaluate_equal(int n, const double *dx, const double *dy, const double *dz, double rc,
                    double inv_sig2, double coef_f, double *fpair, double *g);

}    // namespace GaussWellKernel

#endif
