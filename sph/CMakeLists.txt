# sph: particles, kernels, neighbour search, SPH operator, boundaries (ghosts), contact.
# Depends on core and limiters only.
add_library(fctlab_sph
  kernel.cpp
  particles.cpp
  neighbours.cpp
  boundaries.cpp
  contact.cpp
  sph.cpp
  register.cpp
)
target_link_libraries(fctlab_sph PUBLIC fctlab_limiters fctlab_core PRIVATE fctlab_warnings)
# -Wno-psabi: GCC notes that vectors passed by value changed ABI in GCC 4.6; the explicit
# vectors of sph.cpp's pair sums pass only between always-inline functions of that file (as
# fct.cpp's).
set_source_files_properties(sph.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
