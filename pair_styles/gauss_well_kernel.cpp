/* ----------------------------------------------------------------------
   drumlmp: batch evaluation of the Gaussian well (see the header)

   Built with -ffinite-math-only -fno-signed-zeros (CMakeLists.txt, this
   file only): with them GCC turns the clamp of fast_exp.h into a max
   instruction and vectorises the loop.  The inputs are finite distances,
   so neither flag changes a result here.
------------------------------------------------------------------------- */

#include "gauss_well_kernel.h"
#include "fast_exp.h"

#include <cmath>

// Each kernel is compiled twice, for AVX2 (four doubles per instruction) and for baseline
// x86-64 (SSE2, two); the dynamic loader picks the clone the CPU has (an ifunc), so one build
// runs on every x86-64 node of a cluster and uses AVX2 where it exists.  The AVX2 clone has
// no FMA: every operation rounds as in the baseline clone, elementwise, so both give the same
// bits (tests/test_fused_pair.py compares the trajectories with a build without clones).
// Elsewhere (no x86-64, no glibc ifuncs, or -DDRUMLMP_KERNEL_CLONES=OFF) one plain copy.
#if defined(DRUMLMP_KERNEL_CLONES) && defined(__x86_64__) && defined(__GLIBC__) && \
    defined(__has_attribute)
#if __has_attribute(target_clones)
#define DRUMLMP_KERNEL_TARGETS __attribute__((target_clones("avx2", "default")))
#endif
#endif
#ifndef DRUMLMP_KERNEL_TARGETS
#define DRUMLMP_KERNEL_TARGETS
#endif

// Eqs. 3-4 for one pair: fpair and the Gaussian g; inlined into each kernel and each clone
static inline __attribute__((always_inline)) void well_pair(double rsq, double rc,
                                                            double inv_sig2, double coef_f,
                                                            double &fpair, double &g)
{
  const double r = std::sqrt(rsq);
  const double dr = r - rc;
  g = DrumlmpFastExp::exp_nonpos(-dr * dr * inv_sig2);
  fpair = -coef_f * dr / r * g;
}

// the contact loop's rsq, in its order of operations: the same bits
static inline __attribute__((always_inline)) double rsq_of(double dx, double dy, double dz)
{
  return dx * dx + dy * dy + dz * dz;
}

DRUMLMP_KERNEL_TARGETS
void GaussWellKernel::evaluate(int n, const double *__restrict rsq, const double *__restrict rc,
                               const double *__restrict inv_sig2,
                               const double *__restrict coef_f, double *__restrict fpair,
                               double *__restrict g)
{
  for (int k = 0; k < n; k++) well_pair(rsq[k], rc[k], inv_sig2[k], coef_f[k], fpair[k], g[k]);
}

DRUMLMP_KERNEL_TARGETS
void GaussWellKernel::evaluate_uniform(int n, const double *__restrict dx,
                                       const double *__restrict dy, const double *__restrict dz,
                                       const double *__restrict rc, double inv_sig2,
                                       double coef_f, double *__restrict fpair,
                                       double *__restrict g)
{
  for (int k = 0; k < n; k++)
    well_pair(rsq_of(dx[k], dy[k], dz[k]), rc[k], inv_sig2, coef_f, fpair[k], g[k]);
}

DRUMLMP_KERNEL_TARGETS
void GaussWellKernel::evaluate_equal(int n, const double *__restrict dx,
                                     const double *__restrict dy, const double *__restrict dz,
                                     double rc, double inv_sig2, double coef_f,
                                     double *__restrict fpair, double *__restrict g)
{
  for (int k = 0; k < n; k++)
    well_pair(rsq_of(dx[k], dy[k], dz[k]), rc, inv_sig2, coef_f, fpair[k], g[k]);
}
