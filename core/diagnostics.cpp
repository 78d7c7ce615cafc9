#include "core/diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace fctlab {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
/// A jump of the exact field below this fraction of the field's scene scale is round-off.
constexpr double kNoJump = 1e-6;
}

const char* field_name(Field f) { return f == Field::velocity ? "velocity" : "stress"; }

double field_value(const ProfilePoint& p, Field f) {
  return f == Field::velocity ? p.velocity : p.stress;
}

double total_variation(const std::vector<ProfilePoint>& profile, Field f) {
  double tv = 0;
  const ProfilePoint* prev = nullptr;
  for (const auto& p : profile) {
    if (!std::isfinite(field_value(p, f))) continue;
    if (prev && prev->body == p.body) tv += std::abs(field_value(p, f) - field_value(*prev, f));
    prev = &p;
  }
  return tv;
}

double front_width(const std::vector<ProfilePoint>& profile, Field f, double X_jump, double left,
                   double right, double reach, double spacing) {
  const double jump = right - left;
  if (!(std::abs(jump) > 0)) return kNaN;
  std::vector<std::pair<double, double>> s;  // (X, normalised value 0 -> left state, 1 -> right)
  for (const auto& p : profile) {
    const double u = field_value(p, f);
    if (std::isfinite(u) && std::abs(p.X - X_jump) <= reach) s.emplace_back(p.X, (u - left) / jump);
  }
  std::sort(s.begin(), s.end());
  if (s.size() < 2) return kNaN;
  // The first point that reaches 90 % from the left, then the last point before it that is
  // at or below 10 %; linear interpolation of both crossings.
  std::size_t k90 = 0;
  while (k90 < s.size() && s[k90].second < 0.9) ++k90;
  if (k90 == 0 || k90 == s.size()) return kNaN;
  std::size_t k10 = k90;
  while (k10 > 0 && s[k10].second > 0.1) --k10;
  if (s[k10].second > 0.1) return kNaN;
  auto cross = [&](std::size_t a, double level) {
    const double ua = s[a].second, ub = s[a + 1].second;
    const double w = (ub == ua) ? 0.0 : (level - ua) / (ub - ua);
    return s[a].first + std::clamp(w, 0.0, 1.0) * (s[a + 1].first - s[a].first);
  };
  const double x90 = cross(k90 - 1, 0.9);
  const double x10 = cross(k10, 0.1);
  return std::abs(x90 - x10) / spacing;
}

FieldError measure_error(const std::vector<ProfilePoint>& profile, const ExactSolution& exact,
                         Field f, double t, double spacing, double scale) {
  FieldError e;
  e.time = t;
  e.field = f;
  double wsum = 0, l1 = 0, l2 = 0, linf = 0;
  double umax = -std::numeric_limits<double>::infinity(), umin = -umax;
  for (const auto& p : profile) {
    const double u = field_value(p, f);
    if (!std::isfinite(u)) continue;
    const double w = p.hi - p.lo;
    const double ubar = exact.average(f, p.lo, p.hi, t);  // exact mean over the sample's interval
    const double d = std::abs(u - ubar);
    wsum += w;
    l1 += w * d;
    l2 += w * d * d;
    linf = std::max(linf, d);
    umax = std::max(umax, u);
    umin = std::min(umin, u);
  }
  if (wsum > 0) {
    e.L1 = l1 / wsum;
    e.L2 = std::sqrt(l2 / wsum);
  }
  e.Linf = linf;
  const auto [emin, emax] = exact.range(f, t);
  const auto jumps = exact.jumps(f, t);
  double J = 0;
  const Jump* biggest = nullptr;
  for (const auto& j : jumps) {
    if (std::abs(j.right - j.left) > J) {
      J = std::abs(j.right - j.left);
      biggest = &j;
    }
  }
  if (!(J > kNoJump * scale)) biggest = nullptr;  // round-off: no front to measure
  // The field's largest jump over the reference length includes those across interfaces
  // (CONTRACT.md: "a fraction of the largest jump in that field"): a light flyer rebounding
  // at -50 m/s off a heavy target, whose only front inside a body was its 0.005 m/s pulse,
  // had read an undershoot of 3523 for ringing of 18 m/s (an outside sweep, 2026-12-18).
  J = std::max(J, exact.largest_interface_jump(f, t));
  if (!(J > 0)) J = emax - emin;
  // A field uniform at t but for round-off (waves that cancel in a bonded bar): the scene's
  // scale instead (a sweep of unseen scenes, 2026-12-18: overshoot 1.8e15, the round-off J).
  if (!(J > kNoJump * scale) && scale > 0) J = scale;
  if (J > 0) {
    e.overshoot = std::max(0.0, umax - emax) / J;
    e.undershoot = std::max(0.0, emin - umin) / J;
  }
  e.front_width = kNaN;
  if (biggest) {
    // Search half-way to the neighbouring jumps, at most 50 spacings.
    double reach = 50 * spacing;
    for (const auto& j : jumps) {
      if (&j != biggest) reach = std::min(reach, 0.5 * std::abs(j.X - biggest->X));
    }
    e.front_width = front_width(profile, f, biggest->X, biggest->left, biggest->right, reach, spacing);
  }
  e.total_variation = total_variation(profile, f);
  double etv = 0;
  for (const auto& j : jumps) etv += std::abs(j.right - j.left);
  e.exact_total_variation = etv;
  return e;
}

}  // namespace fctlab
