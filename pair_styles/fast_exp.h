/* -*- c++ -*- -------------------------------------------------------------
   drumlmp: exp(x) for x <= 0, branch-free and table-free, so that a loop of
   it vectorises (gauss_well_kernel.cpp)

     x = k ln2 + r,  |r| <= ln2/2,  exp(x) = 2^k p(r)

   k by rounding x/ln2 with the 1.5*2^52 shift (its low mantissa bits then
   hold k in two's complement), r by Cody-Waite reduction with a 32-bit
   ln2_hi (k*ln2_hi is exact for |k| < 2^21), 2^k written into the exponent
   bits, p the Taylor polynomial of degree 12 (truncation |r|^13/13! < 1.3e-16
   relative) in Estrin's scheme: short dependency chains.
   Max relative error against expl() on 2e7 points of [-708, 0]: 5.4e-16
   (tests/test_fast_exp.py measures it).  Below -708 2^k would be subnormal:
   x is clamped there, so exp(x < -708) returns exp(-708) = 3.3e-308, an
   absolute error below 3.3e-308 (the well is cut at 3 sigma, x >= -9,
   and pair_coeff refuses cutoffs beyond 26 sigma, x >= -676).
------------------------------------------------------------------------- */

#ifndef DRUMLMP_FAST_EXP_H
#define DRUMLMP_FAST_EXP_H

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace DrumlmpFastExp {

constexpr double X_MIN = -708.0;

inline double exp_nonpos(double x)
{
  const double inv_ln2 = 0x1.71547652b82fep+0;
  const double ln2_hi = 0x1.62e42fee00000p-1;    // 32 significant bits
  const double ln2_lo = 0x1.a39ef35793c76p-33;    // ln2 - ln2_hi
  const double shift = 0x1.8p52;

  const double xc = std::max(x, X_MIN);
  const double kd_shifted = xc * inv_ln2 + shift;
  uint64_t ki;
  std::memcpy(&ki, &kd_shifted, sizeof(ki));
  const double kd = kd_shifted - shift;
  const double r = (xc - kd * ln2_hi) - kd * ln2_lo;

  // (k + 1023) << 52: the shift drops the bits above k, the sum wraps into range
  const uint64_t sbits = (ki << 52) + (uint64_t(1023) << 52);
  double scale;
  std::memcpy(&scale, &sbits, sizeof(scale));

  const double r2 = r * r, r4 = r2 * r2, r8 = r4 * r4;
  const double c01 = 1.0 + r;
  const double c23 = 1.0 / 2 + r * (1.0 / 6);
  const double c45 = 1.0 / 24 + r * (1.0 / 120);
  const double c67 = 1.0 / 720 + r * (1.0 / 5040);
  const double c89 = 1.0 / 40320 + r * (1.0 / 362880);
  const double c1011 = 1.0 / 3628800 + r * (1.0 / 39916800);
  const double c12 = 1.0 / 479001600;
  const double p =
      (c01 + r2 * c23) + r4 * (c45 + r2 * c67) + r8 * ((c89 + r2 * c1011) + r4 * c12);
  return scale * p;
}

}    // namespace DrumlmpFastExp

#endif
