# One GoogleTest file per component, plus end-to-end tests of the fctlab executable.
include(GoogleTest)
set(FCTLAB_TEST_SOURCES)
file(GLOB FCTLAB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${FCTLAB_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE fctlab_studies GTest::gtest GTest::gtest_main fctlab_warnings)
  target_compile_definitions(${name} PRIVATE
    FCTLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FCTLAB_EXE="$<TARGET_FILE:fctlab>")
  add_dependencies(${name} fctlab)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

# The benchmark study script runs fctlab_bench (tests/test_bench_study.cpp).
target_compile_definitions(test_bench_study PRIVATE FCTLAB_BENCH="$<TARGET_FILE:fctlab_bench>")
add_dependencies(test_bench_study fctlab_bench)
