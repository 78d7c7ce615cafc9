# limiters: the shared FCT module and the TVD limiter functions. Depends on core only.
add_library(fctlab_limiters
  fct.cpp
  fct_params.cpp
)
target_link_libraries(fctlab_limiters PUBLIC fctlab_core PRIVATE fctlab_warnings)
# fct.cpp: -fno-trapping-math lets GCC turn the limiters' selects into vector blends (the
# floating-point exception flags are never read; no value changes, tests/test_fct.cpp pins
# the bits); -ffp-contract=off forbids fused multiply-adds, so that the run-time-dispatched
# ISA variants of its kernels (fct.cpp) round every operation exactly as the baseline does.
set_source_files_properties(fct.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off")
