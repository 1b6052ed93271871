/* -*- c++ -*- ----------------------------------------------------------
   drumlmp: declaration of LAMMPS' FixNeighHistory (22 Jul 2025 layout).

   The lammps wheel ships no fix_neigh_history.h, but the granular contact
   history lives in that fix, so a pair style with contact history must
   read two of its public members (firstflag, firstvalue) and set one
   (pair).  This mirrors src/fix_neigh_history.h of LAMMPS 22Jul2025
   member by member: the order of the data members IS the ABI.

   Checked against the wheel's liblammps.so (2025.7.22.4.0): its
   FixNeighHistory::post_neighbor() stores nlocal_neigh/nall_neigh at
   offset 0x290 (= sizeof(Fix) = 656), tests use_bit_flag at 0x298, writes
   firstflag[i] through 0x2a0 and firstvalue[i] through 0x2a8, and reads
   pair->list through 0x2b0.  The static_asserts below pin those offsets;
   PairGranHookeHistoryGauss::init_style() also checks the freshly made
   fix at run time (style name, zeroed members) before trusting it.

   Only the data members and the class shape matter: no member function of
   this class is called from the plugin, and it is never constructed here
   (LAMMPS creates it from "fix ID all NEIGH_HISTORY 3").
------------------------------------------------------------------------- */

#ifndef DRUMLMP_FIX_NEIGH_HISTORY_ABI_H
#define DRUMLMP_FIX_NEIGH_HISTORY_ABI_H

#include "fix.h"

#include <cstddef>

namespace LAMMPS_NS {

template <class T> class MyPage;

class FixNeighHistory : public Fix {
 public:
  int nlocal_neigh;       // nlocal at last time neigh list was built
  int nall_neigh;         // ditto for nlocal+nghost
  int use_bit_flag;       // flag whether this fix uses the extra bit in the nlist
  int **firstflag;        // ptr to each atom's neighbor flags
  double **firstvalue;    // ptr to each atom's values
  class Pair *pair;       // ptr to pair style that uses neighbor history

  FixNeighHistory(class LAMMPS *, int, char **);
  ~FixNeighHistory() override;
  int setmask() override;
  void init() override;
  void setup_post_neighbor() override;
  void pre_exchange() override;
  void min_pre_exchange() override;
  void post_neighbor() override;
  void min_post_neighbor() override;
  void post_run() override;

  double memory_usage() override;
  void grow_arrays(int) override;
  void copy_arrays(int, int, int) override;
  void set_arrays(int) override;

  int pack_reverse_comm_size(int, int) override;
  int pack_reverse_comm(int, int, double *) override;
  void unpack_reverse_comm(int, int *, double *) override;
  int pack_exchange(int, double *) override;
  int unpack_exchange(int, double *) override;
  void write_restart(FILE *) override;
  int pack_restart(int, double *) override;
  void unpack_restart(int, int) override;
  int size_restart(int) override;
  int maxsize_restart() override;

  [[nodiscard]] int get_dnum() const { return dnum; }
  [[nodiscard]] int get_maxpartner() const { return maxpartner; }

 protected:
  int newton_pair;        // same as force setting
  int dnum, dnumbytes;    // dnum = # of values per neighbor
  int onesided;           // 1 for line/tri history, else 0

  int maxatom;     // max size of firstflag and firstvalue
  int commflag;    // mode of reverse comm to get ghost info
  double *zeroes;

  int *npartner;            // # of partners of each atom
  tagint **partner;         // global atom IDs for the partners
  double **valuepartner;    // values for the partners
  int maxpartner;           // max # of partners for any of my atoms

  int pgsize, oneatom;           // copy of settings in Neighbor
  MyPage<tagint> *ipage_atom;    // pages of partner atom IDs
  MyPage<double> *dpage_atom;    // pages of partner values

  MyPage<int> *ipage_neigh;       // pages of local atom indices
  MyPage<double> *dpage_neigh;    // pages of partner values

  virtual void pre_exchange_onesided();
  virtual void pre_exchange_newton();
  virtual void pre_exchange_no_newton();
  void allocate_pages();

  enum { DEFAULT, NPARTNER, PERPARTNER };
};

}    // namespace LAMMPS_NS

// offsets seen in the wheel's liblammps.so (see above); offsetof on a
// non-standard-layout class is conditionally supported but exact with GCC/Clang
#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Winvalid-offsetof"
#endif
static_assert(sizeof(LAMMPS_NS::Fix) == 656, "Fix layout differs from LAMMPS 22Jul2025 (wheel)");
static_assert(offsetof(LAMMPS_NS::FixNeighHistory, nlocal_neigh) == 0x290, "FixNeighHistory ABI");
static_assert(offsetof(LAMMPS_NS::FixNeighHistory, use_bit_flag) == 0x298, "FixNeighHistory ABI");
static_assert(offsetof(LAMMPS_NS::FixNeighHistory, firstflag) == 0x2a0, "FixNeighHistory ABI");
static_assert(offsetof(LAMMPS_NS::FixNeighHistory, firstvalue) == 0x2a8, "FixNeighHistory ABI");
static_assert(offsetof(LAMMPS_NS::FixNeighHistory, pair) == 0x2b0, "FixNeighHistory ABI");
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

#endif
