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
# -Wno-psabi: GCC notes that 64-byte vectors passed by value changed ABI in GCC 4.6; the explicit
# vector helpers of fct.cpp are always-inline functions of this file only (the pragma there
# does not silence the note in GCC 12).
set_source_files_properties(fct.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math;-ffp-contract=off;-Wno-psabi")
