"""The plugin's branch-free exp() (pair_styles/fast_exp.h) and the well's batch kernel
(gauss_well_kernel.cpp), compiled here into a small driver and checked against long double
arithmetic (x87, 64-bit mantissa) on many points:

- exp_nonpos(x) on 2e6 points of [-708, 0]: relative error <= 1e-15 (5.4e-16 measured);
- the batch's Gaussian (relative) and force (on the scale of the well's peak force) over the
  whole well (0 .. 3 sigma beyond contact, overlaps down to -0.02 d), monodisperse and
  polydisperse pairs: <= 1e-13, far inside the 1e-6 a cheaper well would be allowed.
"""

from __future__ import annotations

import subprocess
from importlib import resources
from pathlib import Path

import pytest

from drumlmp import plugin

pytestmark = pytest.mark.lammps

DRIVER = r"""
#include "fast_exp.h"
#include "gauss_well_kernel.h"
#include <cmath>
#include <cstdio>
#include <vector>

int main()
{
  double worst_exp = 0.0;
  const long nexp = 2000000;
  for (long i = 0; i <= nexp; i++) {
    const double x = -708.0 * (double) i / nexp;
    const long double ref = expl((long double) x);
    const double got = DrumlmpFastExp::exp_nonpos(x);
    const double rel = (double) fabsl((got - ref) / ref);
    if (rel > worst_exp) worst_exp = rel;
  }

  // pairs of radii (ri, rj): monodisperse 0.5 + 0.5, polydisperse 0.45 + 0.55 and 0.4 + 0.5
  const double radii[3][2] = {{0.5, 0.5}, {0.45, 0.55}, {0.4, 0.5}};
  const double sigma = 0.01, a = 0.1;
  const int m = 100000;
  double worst_f = 0.0, worst_g = 0.0;
  for (const auto &rr : radii) {
    const double radsum = rr[0] + rr[1];
    std::vector<double> rsq(m), rc(m, radsum - sigma), inv(m, 1.0 / (sigma * sigma)),
        coef(m, 2.0 * a / (sigma * sigma)), fpair(m), g(m);
    for (int k = 0; k < m; k++) {
      const double r = radsum - 0.02 + (0.02 + 3.0 * sigma) * k / (m - 1);
      rsq[k] = r * r;
    }
    GaussWellKernel::evaluate(m, rsq.data(), rc.data(), inv.data(), coef.data(), fpair.data(),
                              g.data());
    for (int k = 0; k < m; k++) {
      const long double r = sqrtl((long double) rsq[k]);
      const long double dr = r - (long double) rc[k];
      const long double gl = expl(-dr * dr / ((long double) sigma * sigma));
      const long double fl = -2.0L * a / ((long double) sigma * sigma) * dr * gl / r;
      const double eg = (double) fabsl((g[k] - gl) / gl);
      // on the scale of the well's peak force sqrt(2/e) A / sigma (the force itself goes
      // through 0 at dr = 0, where r - rc cancels in any double arithmetic)
      const double fpeak = std::sqrt(2.0 / std::exp(1.0)) * a / sigma;
      const double ef = (double) fabsl(fpair[k] * r - fl * r) / fpeak;
      if (eg > worst_g) worst_g = eg;
      if (ef > worst_f) worst_f = ef;
    }
  }
  printf("%.6g %.6g %.6g\n", worst_exp, worst_g, worst_f);
  return 0;
}
"""


@pytest.fixture(scope="module")
def errors(tmp_path_factory) -> tuple[float, float, float]:
    src = tmp_path_factory.mktemp("fast_exp")
    pkg = resources.files("drumlmp.pair_styles")
    for name in ("fast_exp.h", "gauss_well_kernel.h", "gauss_well_kernel.cpp"):
        (src / name).write_bytes(pkg.joinpath(name).read_bytes())
    (src / "driver.cpp").write_text(DRIVER)
    exe = Path(src) / "driver"
    # the kernel with the flags CMakeLists.txt gives it, the driver plain
    cxx = plugin.find_compiler()
    kernel_flags = ["-O3", "-fno-math-errno", "-ffinite-math-only", "-fno-signed-zeros"]
    subprocess.run([cxx, *kernel_flags, "-c", "gauss_well_kernel.cpp", "-o", "kernel.o"],
                   cwd=src, check=True)  # fmt: skip
    subprocess.run([cxx, "-O3", "driver.cpp", "kernel.o", "-o", str(exe)], cwd=src, check=True)
    out = subprocess.run([str(exe)], capture_output=True, text=True, check=True).stdout
    e_exp, e_g, e_f = (float(v) for v in out.split())
    return e_exp, e_g, e_f


def test_exp_is_correct_to_two_ulps(errors):
    assert errors[0] <= 1e-15


def test_batch_well_matches_long_double(errors):
    _, e_g, e_f = errors
    # the Gaussian: exp's error plus the rounding of dr^2/sigma^2 (|x| <= 16 here)
    assert e_g <= 1e-13
    # the force (|F| = |fpair| r): the Gaussian's error and the rounding of dr = r - rc,
    # ~1e-16 absolute on dr ~ sigma = 1e-2
    assert e_f <= 1e-13
