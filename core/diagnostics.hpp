#pragma once
// Error norms against the exact solution and profile diagnostics (CONTRACT.md, summary.json):
//   L1   = sum_k w_k |u_k - ubar_k| / sum_k w_k   (mean absolute error over the reference
//          length; w_k = hi - lo, ubar_k the exact mean over [lo, hi]), in field units;
//   L2   = sqrt(sum_k w_k (u_k - ubar_k)^2 / sum_k w_k);
//   Linf = max_k |u_k - ubar_k|;
//   overshoot  = max(0, max_k u_k - max exact) / J,  undershoot = max(0, min exact - min_k u_k) / J,
//          J the largest jump of the exact field at that time (its range if it has no jump),
//          or the scene's scale of the field where neither exceeds 1e-6 of that scale (an
//          exact field uniform at t up to round-off: J was the round-off, overshoots 1e15);
//   front width = the 10-90 % rise distance of the numerical profile across the largest exact
//          jump, in spacings;
//   total variation = sum |u_{k+1} - u_k| within each body.
#include <string>
#include <vector>

#include "core/discretisation.hpp"
#include "core/exact.hpp"

namespace fctlab {

struct FieldError {
  double time = 0;
  Field field = Field::velocity;
  double L1 = 0, L2 = 0, Linf = 0;
  double overshoot = 0, undershoot = 0;
  double front_width = 0;      ///< spacings; NaN when the exact field has no jump
  double total_variation = 0;  ///< field units
  double exact_total_variation = 0;
};

const char* field_name(Field f);
/// The sampled value of a field at a profile point (NaN where the point does not carry it).
double field_value(const ProfilePoint& p, Field f);

/// Errors of one field of a profile at time t against the exact solution. `scale` is the
/// scene's scale of the field (m/s or Pa; 0: none), the overshoots' J where the exact field
/// has no jump at t above 1e-6 of it.
FieldError measure_error(const std::vector<ProfilePoint>& profile, const ExactSolution& exact,
                         Field f, double t, double spacing, double scale = 0);

/// Total variation of a field within bodies (points with NaN skipped).
double total_variation(const std::vector<ProfilePoint>& profile, Field f);

/// 10-90 % width (in spacings) of the numerical rise across the exact jump at X_jump from
/// `left` to `right`, searched within [X_jump - reach, X_jump + reach]. NaN when not found.
double front_width(const std::vector<ProfilePoint>& profile, Field f, double X_jump, double left,
                   double right, double reach, double spacing);

}  // namespace fctlab
