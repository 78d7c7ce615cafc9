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
# staggered_fd.cpp: GCC 12 splits the copy out of the leapfrog's update loops (v_old = v;
# v += dt a) into a memcpy call before the loop (loop distribution), so that a block of
# update_step read v twice and called memcpy twice per 512 nodes; kept whole, BM_StepFd at
# N = 1e7 took 3.7-4.3 against 4.1-4.6 ns per cell (alternating runs, studies/bench/notes.md).
# The arithmetic is the same either way.
set_source_files_properties(staggered_fd.cpp PROPERTIES COMPILE_OPTIONS
                            -fno-tree-loop-distribute-patterns)
