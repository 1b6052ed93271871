# drumlmp Gaussian-cohesion plugin for the PyPI lammps wheel.
#
# Configured by drumlmp/plugin.py (`drumlmp build-plugin`), which passes:
#   LAMMPS_INCLUDE_DIR      <site-packages>/lammps/include/lammps (pair.h, fmt/, ...)
#   MPI_INCLUDE_DIR         folder holding mpi.h (the mpich wheel puts it in <venv>/include)
#   DRUMLMP_LAMMPS_VERSION  LAMMPS version string the plugin is for, e.g. "22 Jul 2025"
#   DRUMLMP_PLUGIN_VERSION  drumlmp version (shown when LAMMPS loads the plugin)
#
# The wheel's LAMMPSConfig.cmake is broken (wrong import prefix), so no
# find_package(LAMMPS): plain include paths, and neither liblammps nor
# libmpi is linked -- their symbols resolve from the process that loads us.
cmake_minimum_required(VERSION 3.16)
project(gausscohesionplugin LANGUAGES CXX)

set(LAMMPS_INCLUDE_DIR "" CACHE PATH "LAMMPS headers (folder with pair.h)")
set(MPI_INCLUDE_DIR "" CACHE PATH "folder with mpi.h")
set(DRUMLMP_LAMMPS_VERSION "" CACHE STRING "LAMMPS version string, e.g. 22 Jul 2025")
set(DRUMLMP_PLUGIN_VERSION "0.1.0" CACHE STRING "drumlmp version")

if(NOT EXISTS "${LAMMPS_INCLUDE_DIR}/pair.h")
  message(FATAL_ERROR "LAMMPS_INCLUDE_DIR='${LAMMPS_INCLUDE_DIR}' has no pair.h")
endif()
if(NOT EXISTS "${MPI_INCLUDE_DIR}/mpi.h")
  message(FATAL_ERROR "MPI_INCLUDE_DIR='${MPI_INCLUDE_DIR}' has no mpi.h")
endif()
if(DRUMLMP_LAMMPS_VERSION STREQUAL "")
  message(FATAL_ERROR "set DRUMLMP_LAMMPS_VERSION, e.g. -DDRUMLMP_LAMMPS_VERSION='22 Jul 2025'")
endif()

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# no errno from sqrt(): its argument is a distance squared, never negative, and the errno
# check puts a compare and branch behind every sqrt of the pair loops
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -fno-math-errno")

# Every source of the plugin, headers included: the one list of them. drumlmp/plugin.py reads
# it from here to hash, copy and build exactly these files, so keep it literal: plain file
# names of this folder, no variables or generator expressions (tests/test_plugin.py checks
# that it names every *.h and *.cpp here and nothing else).
set(DRUMLMP_PLUGIN_SOURCES
  lammpsplugin_abi.h
  gausscohesionplugin.cpp
  pair_gauss_cohesion.h
  pair_gauss_cohesion.cpp
  fix_wall_gauss_cohesion.h
  fix_wall_gauss_cohesion.cpp
  fix_gravity_rotating.h
  fix_gravity_rotating.cpp
  fix_neigh_history_abi.h
  gauss_well_tables.h
  pair_gran_hooke_history_gauss.h
  pair_gran_hooke_history_gauss.cpp
  fast_exp.h
  gauss_well_kernel.h
  gauss_well_kernel.cpp
)
# the well's batch loop vectorises only when GCC may turn the clamp of fast_exp.h into a max
# instruction; its inputs are finite distances, so these flags change no result there
set_source_files_properties(gauss_well_kernel.cpp PROPERTIES
  COMPILE_OPTIONS "-ffinite-math-only;-fno-signed-zeros")
# an AVX2 and a baseline clone of the well's kernel, picked at load time by the CPU
# (gauss_well_kernel.cpp); OFF builds the baseline alone
option(DRUMLMP_KERNEL_CLONES "AVX2 + baseline clones of the well's kernel (x86-64, glibc)" ON)
if(DRUMLMP_KERNEL_CLONES)
  set_property(SOURCE gauss_well_kernel.cpp APPEND PROPERTY
    COMPILE_DEFINITIONS DRUMLMP_KERNEL_CLONES)
endif()
# MODULE: a dlopen()-only object; PREFIX "" gives gausscohesionplugin.so, the
# "*plugin.so" name LAMMPS auto-loads from LAMMPS_PLUGIN_PATH
add_library(gausscohesionplugin MODULE ${DRUMLMP_PLUGIN_SOURCES})
set_target_properties(gausscohesionplugin PROPERTIES
  PREFIX ""
  SUFFIX ".so"
  CXX_STANDARD 17
  CXX_STANDARD_REQUIRED ON
  CXX_EXTENSIONS OFF
  POSITION_INDEPENDENT_CODE ON)
target_include_directories(gausscohesionplugin PRIVATE
  "${CMAKE_CURRENT_SOURCE_DIR}" "${LAMMPS_INCLUDE_DIR}" "${MPI_INCLUDE_DIR}")
target_compile_definitions(gausscohesionplugin PRIVATE
  LAMMPS_SMALLBIG
  "DRUMLMP_LAMMPS_VERSION=\"${DRUMLMP_LAMMPS_VERSION}\""
  "DRUMLMP_PLUGIN_VERSION=\"${DRUMLMP_PLUGIN_VERSION}\"")
target_compile_options(gausscohesionplugin PRIVATE -Wall -Wextra -Wno-unused-parameter)
