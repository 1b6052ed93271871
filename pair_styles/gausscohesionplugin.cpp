/* ----------------------------------------------------------------------
   drumlmp: plugin registration for pair gauss/cohesion,
   gran/hooke/history/gauss, fix wall/gauss/cohesion and fix
   gravity/rotating (the physics lives in their own sources).

   Version check: a plugin is tied to the C++ layout of the LAMMPS it was
   compiled against.  DRUMLMP_LAMMPS_VERSION (e.g. "22 Jul 2025") is set
   by CMake; if the running LAMMPS has another version nothing is
   registered and a warning says how to rebuild.  The running version is
   read through the C library API (lammps_version(), lammps_error()), not
   through LAMMPS class members, because on a mismatch the class layout
   itself is what we cannot trust.
------------------------------------------------------------------------- */

#include "lammpsplugin_abi.h"

#include "fix_gravity_rotating.h"
#include "fix_wall_gauss_cohesion.h"
#include "pair_gauss_cohesion.h"

#include "pair_gran_hooke_history_gauss.h"

#include <cstdio>
#include <cstring>
#include <string>

#ifndef DRUMLMP_LAMMPS_VERSION
#error "define DRUMLMP_LAMMPS_VERSION, e.g. -DDRUMLMP_LAMMPS_VERSION=\"22 Jul 2025\" (CMake does)"
#endif
#ifndef DRUMLMP_PLUGIN_VERSION
#define DRUMLMP_PLUGIN_VERSION "0.1.0"
#endif

using namespace LAMMPS_NS;

// C API of liblammps, resolved from the host process.  Weak, so a LAMMPS
// lacking one of them still loads the .so and we can say what is wrong.
extern "C" {
int lammps_version(void *handle) __attribute__((weak));
void lammps_error(void *handle, int error_type, const char *error_text) __attribute__((weak));
}

static const char *const MONTHS[] = {"Jan", "Feb", "Mar", "Apr", "May", "Jun",
                                     "Jul", "Aug", "Sep", "Oct", "Nov", "Dec"};

// "22 Jul 2025" -> 20250722 (LAMMPS' own num_ver rule); -1 if unparsable
static int version_number(const char *text)
{
  int day = 0, year = 0;
  char mon[4] = {0};
  if (sscanf(text, "%d %3s %d", &day, mon, &year) != 3) return -1;
  for (int m = 0; m < 12; m++)
    if (strcmp(mon, MONTHS[m]) == 0) return year * 10000 + (m + 1) * 100 + day;
  return -1;
}

// 20250722 -> "22 Jul 2025"
static std::string version_text(int num)
{
  const int month = (num / 100) % 100;
  if (num <= 0 || month < 1 || month > 12) return "unknown (" + std::to_string(num) + ")";
  return std::to_string(num % 100) + " " + MONTHS[month - 1] + " " + std::to_string(num / 10000);
}

static Pair *gauss_cohesion_creator(LAMMPS *lmp)
{
  return new PairGaussCohesion(lmp);
}

static Pair *gran_hooke_history_gauss_creator(LAMMPS *lmp)
{
  return new PairGranHookeHistoryGauss(lmp);
}

static Fix *gravity_rotating_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixGravityRotating(lmp, argc, argv);
}

static Fix *wall_gauss_cohesion_creator(LAMMPS *lmp, int argc, char **argv)
{
  return new FixWallGaussCohesion(lmp, argc, argv);
}

extern "C" void lammpsplugin_init(void *lmp, void *handle, void *regfunc)
{
  const int built = version_number(DRUMLMP_LAMMPS_VERSION);
  const int running = lammps_version ? lammps_version(lmp) : -1;
  if (built < 0 || running != built) {
    const std::string msg = std::string("drumlmp gauss/cohesion plugin was built for LAMMPS ") +
        DRUMLMP_LAMMPS_VERSION + " but this is LAMMPS " + version_text(running) +
        ": rebuild it with `drumlmp build-plugin` (pair gauss/cohesion and fix "
        "wall/gauss/cohesion are not loaded)";
    if (lammps_error)
      lammps_error(lmp, 0 /* LMP_ERROR_WARNING */, msg.c_str());
    else
      fprintf(stderr, "WARNING: %s\n", msg.c_str());
    return;
  }

  lammpsplugin_t plugin;
  auto register_plugin = (lammpsplugin_regfunc) regfunc;

  plugin.version = DRUMLMP_LAMMPS_VERSION;
  plugin.author = "drumlmp";
  plugin.handle = handle;

  plugin.style = "pair";
  plugin.name = "gauss/cohesion";
  plugin.info = "drumlmp Gaussian cohesion pair style v" DRUMLMP_PLUGIN_VERSION;
  plugin.creator.v1 = (lammpsplugin_factory1 *) &gauss_cohesion_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "gran/hooke/history/gauss";
  plugin.info = "drumlmp fused Hookean-history contact + Gaussian cohesion pair style v" DRUMLMP_PLUGIN_VERSION;
  plugin.creator.v1 = (lammpsplugin_factory1 *) &gran_hooke_history_gauss_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.style = "fix";
  plugin.name = "wall/gauss/cohesion";
  plugin.info = "drumlmp Gaussian wall cohesion fix style v" DRUMLMP_PLUGIN_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &wall_gauss_cohesion_creator;
  (*register_plugin)(&plugin, lmp);

  plugin.name = "gravity/rotating";
  plugin.info = "drumlmp rotating gravity fix style (no per-step energy and virial) v" DRUMLMP_PLUGIN_VERSION;
  plugin.creator.v2 = (lammpsplugin_factory2 *) &gravity_rotating_creator;
  (*register_plugin)(&plugin, lmp);
}
