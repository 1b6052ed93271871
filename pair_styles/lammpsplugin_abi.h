/* -*- c++ -*- ----------------------------------------------------------
   drumlmp: our own declaration of the LAMMPS plugin registration ABI.

   The lammps wheel ships no lammpsplugin.h, so this mirrors the layout of
   src/lammpsplugin.h in LAMMPS 22Jul2025 field by field.  The order is the
   ABI: LAMMPS reads these members by offset from the struct we pass to its
   register function.  Older LAMMPS copies (no author, no handle) differ:
   do not "update" this from such a copy.
------------------------------------------------------------------------- */

#ifndef DRUMLMP_LAMMPSPLUGIN_ABI_H
#define DRUMLMP_LAMMPSPLUGIN_ABI_H

extern "C" {

// one-argument factory: pair, bond, ... styles (LAMMPS *)
typedef void *(lammpsplugin_factory1)(void *);
// three-argument factory: fix, compute, ... styles (LAMMPS *, int narg, char **arg)
typedef void *(lammpsplugin_factory2)(void *, int, char **);

typedef struct {
  const char *version;    // LAMMPS version string the plugin was compiled for
  const char *style;      // "pair", "fix", ...
  const char *name;       // style name as used in the input
  const char *info;       // one-line description printed on load
  const char *author;
  union {
    lammpsplugin_factory1 *v1;
    lammpsplugin_factory2 *v2;
  } creator;
  void *handle;    // dlopen() handle passed to lammpsplugin_init()
} lammpsplugin_t;

typedef void (*lammpsplugin_regfunc)(lammpsplugin_t *, void *);

// entry point looked up with dlsym() by LAMMPS' plugin loader
void lammpsplugin_init(void *lmp, void *handle, void *regfunc);
}

#endif
