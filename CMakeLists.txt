# fctlab: one FCT module shared by a meshed (fd/) and a meshfree (sph/) Lagrangian solver.
# Dependencies point one way: core <- limiters <- {fd, sph} <- studies (DESIGN.md).
cmake_minimum_required(VERSION 3.22)
project(fctlab VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "In-source builds are refused: use  cmake -S . -B build")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# The executable lands at <build dir>/fctlab (issue 2).
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

option(FCTLAB_CHECK_INVARIANTS "Expensive invariant checks (bounds, conservation) in the time loop" OFF)
option(FCTLAB_BUILD_TESTS "Build the GoogleTest suite" ON)

# --- Debian packages, found, never vendored (DESIGN.md, Facts: MPI before SUNDIALS) ---
find_package(MPI REQUIRED COMPONENTS C CXX)
find_package(SUNDIALS 6.4 REQUIRED CONFIG COMPONENTS arkode cvode nvecserial)
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC REQUIRED IMPORTED_TARGET PETSc)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fmt REQUIRED)

# -ffp-contract=off: no a * b + c becomes a fused multiply-add. The baseline x86-64 and AVX2
# code has no FMA anyway; the AVX-512 variants chosen at run time (core/simd.hpp,
# limiters/fct.cpp) would get it (avx512f brings FMA, and GCC's default for C++ is
# -ffp-contract=fast), and would then round differently from the baseline. With it off every
# variant gives bitwise the same numbers (the tests compare them). -fno-math-errno: std::sqrt
# need not set errno (never read), so that loops taking square roots vectorise;
# -fno-trapping-math: GCC may compute both sides of a select (a vector blend) since no code
# here reads the floating-point exception flags or traps on them. None of the three changes
# a value.
add_compile_options(-ffp-contract=off -fno-math-errno -fno-trapping-math)
add_library(fctlab_warnings INTERFACE)
target_compile_options(fctlab_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion)
if(FCTLAB_CHECK_INVARIANTS)
  target_compile_definitions(fctlab_warnings INTERFACE FCTLAB_CHECK_INVARIANTS=1)
endif()

add_subdirectory(core)
add_subdirectory(limiters)
add_subdirectory(fd)
add_subdirectory(sph)
add_subdirectory(studies)

if(FCTLAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
