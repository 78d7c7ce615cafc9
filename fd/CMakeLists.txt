# fd: meshed discretisations. The staggered-grid Lagrangian FD solver ("fd"): grid, contact at
# separable interfaces, von Neumann-Richtmyer viscosity, and the Discretisation itself; the
# cell-centred Godunov / wave-propagation finite volumes ("fv") on the same grid; the shared
# reading of method.fct. Depends on limiters (FCT, TVD) and core only.
add_library(fctlab_fd
  staggered_grid.cpp
  contact.cpp
  viscosity.cpp
  staggered_fd.cpp
  fv_godunov.cpp
  register.cpp
)
target_link_libraries(fctlab_fd PUBLIC fctlab_limiters fctlab_core PRIVATE fctlab_warnings)
