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
  simd.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
)
# The commit the build is made from, regenerated at every build (rewritten only on a change).
add_custom_target(fctlab_build_info
  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR}
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp -DVERSION=${PROJECT_VERSION}
          "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
          -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/build_info.cmake
  BYPRODUCTS ${CMAKE_CURRENT_BINARY_DIR}/build_info.cpp
  COMMENT "fctlab build info (git describe)")
add_dependencies(fctlab_core fctlab_build_info)
target_include_directories(fctlab_core PUBLIC ${PROJECT_SOURCE_DIR})
# SUNDIALS and PETSc are implementation details of the integrator adapters (their headers
# appear only in core/*.cpp and core/nvector_span.hpp / core/sundials_integrator.hpp, which
# only those .cpp include): PRIVATE. The SUNDIALS build here has MPI on, so MPI::MPI_C too.
target_link_libraries(fctlab_core
  PUBLIC yaml-cpp fmt::fmt nlohmann_json::nlohmann_json
  PRIVATE fctlab_warnings
          SUNDIALS::arkode_shared SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
          PkgConfig::PETSC MPI::MPI_C)
