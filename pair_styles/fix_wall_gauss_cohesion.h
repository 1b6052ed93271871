/* -*- c++ -*- ----------------------------------------------------------
   drumlmp: fix wall/gauss/cohesion

   fix ID group wall/gauss/cohesion A sigma region RegionID [cutoff_extra k]

   Gaussian cohesion between each sphere of the group and the surface of a
   region, with the pair style's law and r = distance from the sphere
   centre to the surface:
     U = -A exp(-(r - rc)^2 / sigma^2),  rc = radius - sigma,  r < rc + k sigma
------------------------------------------------------------------------- */

#ifndef LMP_FIX_WALL_GAUSS_COHESION_H
#define LMP_FIX_WALL_GAUSS_COHESION_H

#include "fix.h"

namespace LAMMPS_NS {

class FixWallGaussCohesion : public Fix {
 public:
  FixWallGaussCohesion(class LAMMPS *, int, char **);
  ~FixWallGaussCohesion() override;
  int setmask() override;
  void init() override;
  void setup(int) override;
  void min_setup(int) override;
  void post_force(int) override;
  void min_post_force(int) override;
  double compute_scalar() override;
  double compute_vector(int) override;

 private:
  double a, sigma, cut_extra;
  double coef_f, inv_sig2;
  char *idregion;
  class Region *region;

  double ewall[4], ewall_all[4];    // energy, force on the wall (x, y, z)
  int eflag;                        // 1 once ewall_all is summed for this step
};

}    // namespace LAMMPS_NS

#endif
