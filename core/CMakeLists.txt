# core: state, scene + parameters, materials, exact solutions, integrators, diagnostics,
# output, run loop. Depends on no other fctlab folder.
add_library(fctlab_core
  params.cpp
  material.cpp
  scene.cpp
  exact.cpp
  discretisation.cpp
  integrator.cpp
  sundials_integrator.cpp
  nvector_fast.cpp
  integrators_arkode.cpp
  integrators_cvode.cpp
  integrators_petsc.cpp
  diagnostics.cpp
  output.cpp
  run.cpp
)
target_include_directories(fctlab_core PUBLIC ${PROJECT_SOURCE_DIR})
# SUNDIALS and PETSc are implementation details of the integrator adapters (their headers
# appear only in core/*.cpp and core/nvector_span.hpp / core/sundials_integrator.hpp, which
# only those .cpp include): PRIVATE. The SUNDIALS build here has MPI on, so MPI::MPI_C too.
target_link_libraries(fctlab_core
  PUBLIC yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE fctlab_warnings
          SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          PkgConfig::PETSC MPI::MPI_C)
