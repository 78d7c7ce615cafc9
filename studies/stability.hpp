#pragma once
// The stability study (issue 5): for each case (a scene with overrides), each method of a grid
// (discretisation x stabilisation x integrator) and each value of an optional sweep, either
// the largest stable Courant number by bisection, or the outcome and errors at given Courant
// numbers, or the spacing limits of the machine.
//
// The stability test (stated in every report): a run of `transits` wave transits (one transit
// = sum over bodies of length / wave speed) at Courant number C is STABLE when
//   1. it completes: no non-finite value, and the run loop's own instability detection (total
//      energy above twice the largest exact energy so far, checked every 16 steps;
//      core/run.cpp) does not fire; any other numerical failure (step-size collapse, a
//      nonlinear solver that does not converge) also counts as unstable, and its message is
//      recorded;
//   2. its total energy does not grow: E_final <= (1 + energy_growth) E_initial, energy_growth
//      = 0.01 by default (from summary.json's conservation block, energy_relative_change).
//
// Bisection: from `start` the Courant number is doubled while stable (up to `max`) or halved
// while unstable (down to `min`); the bracket [largest stable, smallest unstable] is then
// halved until its width is below `tolerance` times its lower end. It assumes one stability
// interval (0, C*]: it reports the edge of the interval that contains `start`.
//
//   study: stability
//   kind: stability
//   description: ...
//   test: {transits: 5, energy_growth: 0.01}
//   bisection: {start: 0.5, min: 0.02, max: 10, tolerance: 0.01, max_runs: 24}
//   budget: {max_run_seconds: 60}       # a run beyond this is stopped: outcome timeout
//   grid: {discretisations: [...], stabilisations: [...], integrators: [...], methods: [...]}
//   cases:
//     - label: flyer                    # a folder-safe name
//       title: "..."                    # what the case is, for the report
//       scene: scenes/flyer_impact.yaml # relative to the study file
//       set: [method.spacing=2.5e-4]
//       mode: bisect                    # bisect (default) | fixed | spacing_limits
//       cfls: [0.5, 1.2]                # fixed: the Courant numbers to run (or cfl: C)
//       transits: 5                     # this case's run length (default: test.transits)
//       sweep: {key: bodies.0.velocity, values: [0.05, 0.5, 5, 50, 500]}
//                                       # key `transits` sweeps the run length
//       invariance: 0.01                # fixed + sweep: relative L1 may not vary more than this
//       grid: {...}                     # this case's own method grid (default: the study's)
//       skip: "why"                     # listed in the report, not run
//       memory_fraction: 0.1            # spacing_limits: the finest run uses this fraction of
//       steps: 20                       #   the memory guard's point count, for `steps` steps
//   plot: plots/stability.py
//
// Writes OUT/stability.csv (one row per case, sweep value, method and Courant number or
// probe) and OUT/stability.md (the test, the tables, the findings per case).
#include <string>

#include "core/params.hpp"
#include "studies/study.hpp"

namespace fctlab {

int run_stability_study(Params& root, const std::string& file, const StudyOptions& options);

}  // namespace fctlab
