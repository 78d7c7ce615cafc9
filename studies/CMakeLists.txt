# studies: the fctlab executable, the study runner, scenes and plot scripts.
# Study kinds: runs (study.cpp), work_precision and stability (issue 5), with shared plumbing.
find_package(Threads REQUIRED)
add_library(fctlab_studies catalogue.cpp study.cpp study_common.cpp work_precision.cpp
            stability.cpp)
target_link_libraries(fctlab_studies PUBLIC fctlab_fd fctlab_sph fctlab_limiters fctlab_core
                      PRIVATE fctlab_warnings Threads::Threads)

# `fctlab run --plot` runs plots/profiles.py, embedded in the executable (rebuilt when the
# script changes).
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/profiles_plot_script.cpp
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/plots/profiles.py
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/profiles_plot_script.cpp
          -DSYMBOL=kProfilesPlotScript -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/plots/profiles.py
          ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "embedding plots/profiles.py")
add_executable(fctlab main.cpp aligned_new.cpp ${CMAKE_CURRENT_BINARY_DIR}/profiles_plot_script.cpp)
target_link_libraries(fctlab PRIVATE fctlab_studies CLI11::CLI11 fctlab_warnings)

# Google Benchmark kernels (issue 6): <build dir>/fctlab_bench
find_package(benchmark REQUIRED)
add_executable(fctlab_bench bench/bench.cpp)
target_link_libraries(fctlab_bench PRIVATE fctlab_studies benchmark::benchmark fctlab_warnings)
