# limiters: the shared FCT module and the TVD limiter functions. Depends on core only.
add_library(fctlab_limiters
  fct.cpp
  fct_tied.cpp
  fct_params.cpp
)
target_link_libraries(fctlab_limiters PUBLIC fctlab_core PRIVATE fctlab_warnings)
# fct.cpp: the project-wide -fno-trapping-math and -ffp-contract=off (top-level CMakeLists.txt)
# let GCC turn the limiters' selects into vector blends and keep every ISA variant's rounding
# that of the baseline (tests/test_fct.cpp pins the bits). -Wno-psabi: GCC notes that 64-byte
# vectors passed by value changed ABI in GCC 4.6; the explicit vector helpers of fct.cpp are
# always-inline functions of this file only (the pragma there does not silence the note in
# GCC 12).
set_source_files_properties(fct.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
