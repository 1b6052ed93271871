/* -*- c++ -*- ----------------------------------------------------------
   drumlmp: fix gravity/rotating

   fix ID group gravity/rotating g omega

   Gravity of magnitude g turning counter-clockwise about +z at omega
   (rad/time), pointing along -y at time 0:

     a(t) = g (sin(omega t), -cos(omega t), 0),   t = LAMMPS' elapsed time

   The force on every atom of the group is m a(t), the same to the bit as

     variable gx equal sin(v_omega*time)
     variable gy equal -cos(v_omega*time)
     fix      ID group gravity g vector v_gx v_gy 0.0

   (same expressions, same order of operations, including fix gravity's
   normalisation of the direction).  Why it exists: fix gravity with
   equal-style variables calls modify->addstep_compute(step + 1) on every
   step, which makes LAMMPS' thermo computes ask every pair style for
   energy and virial on every step; this fix needs no variable, so energy
   and virial are computed only on the steps that print or dump them.
------------------------------------------------------------------------- */

#ifndef LMP_FIX_GRAVITY_ROTATING_H
#define LMP_FIX_GRAVITY_ROTATING_H

#include "fix.h"

namespace LAMMPS_NS {

class FixGravityRotating : public Fix {
 public:
  FixGravityRotating(class LAMMPS *, int, char **);
  int setmask() override;
  void init() override;
  void setup(int) override;
  void post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;

 private:
  double magnitude, omega;
  double acc[3];                // acceleration of this step
  double egrav, egrav_all;      // potential energy in the field
  int eflag;                    // 1 once egrav_all is summed for this step
  void set_acceleration();
};

}    // namespace LAMMPS_NS

#endif
