// Exact solution of linear acoustics in a chain of bodies (see core/exact.hpp).
//
// Formulation (Riemann invariants, all in Pa). In one body with density rho0, constrained
// modulus M, wave speed c = sqrt(M / rho0) and impedance Z = rho0 c,
//     rho0 v_t = sigma_X,  sigma_t = M v_X
// has the two invariants
//     R = sigma - Z v,  R_t + c R_X = 0   (carried to the right at +c),
//     L = sigma + Z v,  L_t - c L_X = 0   (carried to the left at -c),
// and back:  v = (L - R) / (2 Z),  sigma = (L + R) / 2.                              (1)
// R enters the body [a, b] at its left end X = a and L at its right end X = b, so
//     R(X, t) = hR(t - (X - a) / c),    L(X, t) = hL(t - (b - X) / c),                (2)
// where hR(tau), hL(tau) are the signal "histories": the value emitted at the end at the
// emission time tau. For tau < 0 they hold the initial values (uniform velocity v0, zero
// stress: R = -Z v0, L = +Z v0). Each history is piecewise constant in tau; one breakpoint is
// one wave front, at X = a + c (t - tau) (R) or X = b - c (t - tau) (L).
//
// The ends and interfaces ("nodes") are where histories are made. A node sees the incoming
// invariants (the other history of each adjacent body, delayed by the transit time
// T = (b - a) / c) and emits the outgoing ones from the exact Riemann solution:
//   free end         sigma = 0:  outgoing = -incoming                                  (3)
//   velocity V end   left:  R = L - 2 Z V;   right:  L = R + 2 Z V                      (4)
//   contact (bonded, or closed separable) between Z1 (left, incoming R1) and Z2 (right,
//   incoming L2): sigma - Z1 v = R1 and sigma + Z2 v = L2 give
//       v* = (L2 - R1) / (Z1 + Z2),   sigma* = (Z2 R1 + Z1 L2) / (Z1 + Z2),            (5)
//       outgoing  L1 = sigma* + Z1 v*,   R2 = sigma* - Z2 v*.
//   For stress-free faces (R1 = -Z1 vL, L2 = Z2 vR) this is v* = (Z1 vL + Z2 vR)/(Z1 + Z2).
//   open separable interface: both faces free, L1 = -R1, R2 = -L2; face velocities
//       vL = -R1 / Z1,  vR = L2 / Z2,   d gap / dt = vR - vL = L2 / Z2 + R1 / Z1.        (6)
//   Note sigma* > 0  <=>  d gap/dt of the free faces > 0 (multiply (6) by Z1 Z2): a closed
//   separable interface opens exactly when the contact solution would be tensile, and an
//   interface whose gap has shut closes exactly when the contact stress is compressive.
//
// Because incoming values change only at breakpoints, a node needs re-evaluating only at
// arrival times tau_k + T and at gap-closure times: an event queue in time order. A node's
// output at time t depends only on emissions at times <= t - T_min, so processing the events
// in order up to a horizon makes every history complete up to that horizon; queries extend the
// horizon lazily. All queries are then closed-form: point values by binary search in (2),
// integrals over X by integrals of the histories over tau (prefix sums), positions by
// integrals over time (piecewise linear in t), energy from (L^2 + R^2) / (4 M) (below).
//
// Numerical tolerances (the only approximations; everything else is exact to round-off):
//  - events at one node closer than eps_t = 1e-9 of the shortest transit time are treated as
//    simultaneous (they are the same instant up to round-off in exact arithmetic);
//  - an outgoing invariant that changes by less than 1e-14 of Z * (velocity scale) is not
//    emitted (pruning: waves multiply at impedance contrasts and decay geometrically);
//  - a separable interface is tensile when sigma* > 1e-12 Z_max * (velocity scale), and shut
//    when its gap is below 1e-12 of the scene length.
#include "core/exact.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>

#include "core/errors.hpp"

namespace fctlab {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
/// Guard against run-away reverberation (each front costs 40-70 bytes with its queue entry:
/// 5e6 fronts, 200-350 MB and 2 s, measured). Measured on the fuzzing sweep of 2026-12-17: a
/// steel / PMMA / steel sandwich of 1 cm layers, bonded, passes it after about 1500 transits
/// of the middle layer; the shipped scenes stay far below it.
constexpr std::size_t kMaxFronts = 5'000'000;

/// A piecewise-constant signal history h(tau): h = val[k] for tau[k] <= tau < tau[k+1], with the
/// sentinel tau[0] = -inf holding the initial value. c1[k], c2[k] are the integrals of h and h^2
/// from tau = 0 to tau[k] (k >= 1; every breakpoint is at tau >= 0).
class History {
 public:
  explicit History(double initial) : tau_{-kInf}, val_{initial}, c1_{0.0}, c2_{0.0} {}

  double last() const { return val_.back(); }
  std::size_t fronts() const { return tau_.size() - 1; }
  const std::vector<double>& times() const { return tau_; }

  void append(double tau, double value) {
    c1_.push_back(cumulative(tau, false));
    c2_.push_back(cumulative(tau, true));
    tau_.push_back(tau);
    val_.push_back(value);
  }

  /// Index k of the segment holding tau (the value after a breakpoint at exactly tau).
  std::size_t index(double tau) const {
    return static_cast<std::size_t>(std::upper_bound(tau_.begin(), tau_.end(), tau) -
                                    tau_.begin()) - 1;
  }
  double at(double tau) const { return val_[index(tau)]; }

  /// Integral of h (squared = false) or h^2 over [lo, hi], exact for the step function. Few
  /// segments are summed directly (no cancellation); many use the prefix sums.
  double integral(double lo, double hi, bool squared) const {
    const std::size_t k1 = index(lo), k2 = index(hi);
    auto h = [&](std::size_t k) { return squared ? val_[k] * val_[k] : val_[k]; };
    if (k1 == k2) return h(k1) * (hi - lo);
    if (k2 - k1 <= 32) {
      double s = h(k1) * (tau_[k1 + 1] - lo);
      for (std::size_t k = k1 + 1; k < k2; ++k) s += h(k) * (tau_[k + 1] - tau_[k]);
      return s + h(k2) * (hi - tau_[k2]);
    }
    return cumulative(hi, squared) - cumulative(lo, squared);
  }

 private:
  std::vector<double> tau_, val_, c1_, c2_;

  /// Integral from 0 to tau of h or h^2.
  double cumulative(double tau, bool squared) const {
    const std::size_t k = index(tau);
    const double h = squared ? val_[k] * val_[k] : val_[k];
    if (k == 0) return h * tau;  // before the first breakpoint (>= 0): constant initial value
    return (squared ? c2_[k] : c1_[k]) + h * (tau - tau_[k]);
  }
};

/// One body with its material constants and its two histories, per (2).
struct BodyData {
  double a = 0, b = 0;               // reference extent, m
  double rho = 0, M = 0, c = 0, Z = 0;  // kg/m^3, Pa, m/s, Pa s/m
  double T = 0;                      // transit time (b - a) / c, s
  double tol = 0;                    // pruning threshold for its invariants, Pa
  double xtol = 0;                   // fronts closer than this are one front, m
  History R{0.0}, L{0.0};            // R emitted at a, L emitted at b
};

/// One piece of the gap history of an interface: gap(t) = g + rate (t - t0) for t >= t0.
struct GapSegment {
  double t0 = 0, g = 0, rate = 0;  // s, m, m/s
};

struct InterfaceData {
  bool separable = true;
  bool open = false;
  int version = 0;  // invalidates closure events scheduled before the last re-evaluation
  std::vector<GapSegment> gap{GapSegment{}};

  double gap_at(double t) const {
    auto it = std::upper_bound(gap.begin(), gap.end(), t,
                               [](double x, const GapSegment& s) { return x < s.t0; });
    if (it == gap.begin()) return std::max(0.0, gap.front().g);
    --it;
    return std::max(0.0, it->g + it->rate * (t - it->t0));
  }
};

/// An entry of the event queue: node `node` must be re-evaluated (closure events carry the
/// interface version they were scheduled with).
struct Event {
  int node = 0;
  bool closure = false;
  int version = 0;
};

/// The piecewise-constant profile of one field in one body: value[i] on (x[i], x[i+1]).
struct Profile {
  std::vector<double> x, value;
};

}  // namespace

struct ExactSolution::Impl {
  std::vector<BodyData> bodies;
  std::vector<InterfaceData> interfaces;  // interfaces[i] is node i + 1, between bodies i, i+1
  Boundary left, right;
  double eps_t = 0;      // simultaneity window, s
  double tol_sigma = 0;  // tension threshold of separable interfaces, Pa
  double gap_tol = 0;    // a gap below this is shut, m
  double horizon = -kInf;  // every history is complete for tau <= horizon
  std::multimap<double, Event> queue;
  std::size_t fronts = 0;

  explicit Impl(const Scene& scene);

  int nodes() const { return static_cast<int>(bodies.size()) + 1; }
  void extend_to(double t);
  void process(int node, double t, bool closure);
  void emit(History& h, double t, double value, double tol, int target_node, double delay);

  int locate(double X) const;
  double evaluate(int j, Field f, double X, double t) const;
  /// Integrals over [x1, x2] (inside body j) of R and L (first, second), Pa m.
  std::pair<double, double> integrals(int j, double x1, double x2, double t, bool squared) const;
  Profile profile(int j, Field f, double t) const;
};

ExactSolution::Impl::Impl(const Scene& scene) : left(scene.left), right(scene.right) {
  if (scene.bodies.empty()) throw InputError("exact solution: the scene has no bodies");
  const int nb = static_cast<int>(scene.bodies.size());
  // Velocity scale for the tolerances: the largest velocity difference in the data (bodies
  // and prescribed ends), floored at 10 % of the largest speed so that round-off of a large
  // common velocity is never mistaken for a wave.
  double vmin = kInf, vmax = -kInf;
  auto see = [&](double v) { vmin = std::min(vmin, v); vmax = std::max(vmax, v); };
  for (const Body& b : scene.bodies) see(b.velocity);
  if (left.prescribes_velocity()) see(left.prescribed_velocity());
  if (right.prescribes_velocity()) see(right.prescribed_velocity());
  double vscale = std::max(vmax - vmin, 0.1 * std::max(std::abs(vmin), std::abs(vmax)));
  if (!(vscale > 0)) vscale = 1.0;  // nothing moves: any scale, nothing is emitted

  double tmin = kInf, zmax = 0;
  for (int j = 0; j < nb; ++j) {
    const Body& body = scene.bodies[j];
    if (body.material < 0 || body.material >= static_cast<int>(scene.materials.size())) {
      throw InputError(fmt::format("exact solution: body '{}' has no material", body.name));
    }
    if (!(body.to > body.from)) {
      throw InputError(fmt::format("exact solution: body '{}' has non-positive length", body.name));
    }
    if (j > 0 && body.from < scene.bodies[j - 1].to) {
      throw InputError(fmt::format("exact solution: body '{}' overlaps body '{}'", body.name,
                                   scene.bodies[j - 1].name));
    }
    const Material& m = scene.material_of(body);
    BodyData d;
    d.a = body.from;
    d.b = body.to;
    d.rho = m.density();
    d.M = m.modulus(0.0);
    d.c = std::sqrt(d.M / d.rho);
    d.Z = d.rho * d.c;
    d.T = (d.b - d.a) / d.c;
    d.tol = 1e-14 * d.Z * vscale;
    d.R = History(-d.Z * body.velocity);  // R = sigma - Z v with sigma = 0
    d.L = History(+d.Z * body.velocity);  // L = sigma + Z v
    tmin = std::min(tmin, d.T);
    zmax = std::max(zmax, d.Z);
    bodies.push_back(std::move(d));
  }
  eps_t = 1e-9 * tmin;
  tol_sigma = 1e-12 * zmax * vscale;
  gap_tol = 1e-12 * (bodies.back().b - bodies.front().a);
  for (BodyData& d : bodies) d.xtol = std::max(4.0 * d.c * eps_t, 1e-13 * (d.b - d.a));

  for (int i = 0; i + 1 < nb; ++i) {
    InterfaceData f;
    f.separable = scene.interfaces == InterfaceKind::separable;
    const double g0 = bodies[i + 1].a - bodies[i].b;
    if (!f.separable && g0 > gap_tol) {
      throw InputError(fmt::format("exact solution: bonded bodies '{}' and '{}' must touch (gap {} m)",
                                   scene.bodies[i].name, scene.bodies[i + 1].name, g0));
    }
    // A separable interface starts open (stress-free faces); the event at t = 0 closes it
    // at once if the faces touch and the contact stress (5) is compressive (an impact).
    f.open = f.separable;
    f.gap.front() = GapSegment{0.0, g0 > gap_tol ? g0 : 0.0, 0.0};
    interfaces.push_back(f);
  }
  for (int n = 0; n < nodes(); ++n) queue.emplace(0.0, Event{n, false, 0});
}

void ExactSolution::Impl::emit(History& h, double t, double value, double tol, int target_node,
                               double delay) {
  if (std::abs(value - h.last()) <= tol) return;  // negligible wave: pruned
  h.append(t, value);
  queue.emplace(t + delay, Event{target_node, false, 0});
  if (++fronts > kMaxFronts) {
    throw ExactTooCostly(fmt::format(
        "exact solution: more than {} wave fronts by t = {} s; the scene reverberates too much "
        "for wave tracking",
        kMaxFronts, t));
  }
}

void ExactSolution::Impl::process(int node, double t, bool closure) {
  const int nb = static_cast<int>(bodies.size());
  // Incoming values just after every arrival of this instant (the group spans eps_t).
  const double te = t + eps_t;
  // Left end of body 0: incoming L, outgoing R, by (3) or (4).
  if (node == 0) {
    BodyData& d = bodies[0];
    const double Lin = d.L.at(te - d.T);
    const double Rout = left.prescribes_velocity() ? Lin - 2.0 * d.Z * left.prescribed_velocity()
                                                   : -Lin;
    emit(d.R, t, Rout, d.tol, 1, d.T);
  }
  // Right end of the last body: incoming R, outgoing L.
  if (node == nb) {
    BodyData& d = bodies[nb - 1];
    const double Rin = d.R.at(te - d.T);
    const double Lout = right.prescribes_velocity()
                            ? Rin + 2.0 * d.Z * right.prescribed_velocity()
                            : -Rin;
    emit(d.L, t, Lout, d.tol, nb - 1, d.T);
  }
  if (node == 0 || node == nb) return;

  // Interface between bodies node-1 (left, "1") and node (right, "2").
  InterfaceData& f = interfaces[node - 1];
  BodyData& b1 = bodies[node - 1];
  BodyData& b2 = bodies[node];
  const double R1 = b1.R.at(te - b1.T);  // arriving from the left, Pa
  const double L2 = b2.L.at(te - b2.T);  // arriving from the right, Pa
  const double zsum = b1.Z + b2.Z;
  const double vstar = (L2 - R1) / zsum;                  // (5), m/s
  const double sstar = (b2.Z * R1 + b1.Z * L2) / zsum;    // (5), Pa
  const double rate_free = L2 / b2.Z + R1 / b1.Z;         // (6), m/s

  bool contact = true;
  ++f.version;  // any closure event scheduled before now is stale
  if (f.separable) {
    if (!f.open) {
      if (sstar > tol_sigma) {  // would carry tension: opens, gap 0 and growing
        f.open = true;
        f.gap.push_back(GapSegment{t, 0.0, rate_free});
        contact = false;
      }
    } else {
      const double g = closure ? 0.0 : f.gap_at(t);
      const bool shut = g <= gap_tol || (rate_free < 0 && g <= -rate_free * eps_t);
      if (shut && sstar <= tol_sigma) {  // faces meet with compression: impact, closes
        f.open = false;
        f.gap.push_back(GapSegment{t, 0.0, 0.0});
      } else {
        contact = false;
        f.gap.push_back(GapSegment{t, g, rate_free});
        if (rate_free < 0 && g > 0) {  // faces approach: closes when the gap shuts
          queue.emplace(t + g / -rate_free, Event{node, true, f.version});
        }
      }
    }
  }
  double L1, R2;
  if (contact) {
    L1 = sstar + b1.Z * vstar;  // (5)
    R2 = sstar - b2.Z * vstar;
  } else {
    L1 = -R1;  // free faces (3)
    R2 = -L2;
  }
  emit(b1.L, t, L1, b1.tol, node - 1, b1.T);
  emit(b2.R, t, R2, b2.tol, node + 1, b2.T);
}

void ExactSolution::Impl::extend_to(double t) {
  if (!(t >= 0)) throw std::invalid_argument(fmt::format("exact solution: time {} s < 0", t));
  if (t <= horizon) return;
  while (!queue.empty() && queue.begin()->first <= t) {
    const double tg = queue.begin()->first;
    const int node = queue.begin()->second.node;
    // Gather every event of this node within eps_t: one instant up to round-off. All of them
    // are queued already: events are created at least T_min after the event creating them.
    // Closure events whose interface was re-evaluated since they were scheduled are stale.
    bool closure = false, arrival = false;
    for (auto it = queue.begin(); it != queue.end() && it->first <= tg + eps_t;) {
      if (it->second.node != node) {
        ++it;
        continue;
      }
      if (!it->second.closure) {
        arrival = true;
      } else if (it->second.version == interfaces[node - 1].version) {
        closure = true;
      }
      it = queue.erase(it);
    }
    if (arrival || closure) process(node, tg, closure);
  }
  horizon = t;
}

int ExactSolution::Impl::locate(double X) const {
  const int nb = static_cast<int>(bodies.size());
  // Exact containment first: the first body with b >= X (a shared face belongs to the left
  // body); then, for points just outside an end, a round-off tolerance of 1e-12 body lengths.
  auto it = std::lower_bound(bodies.begin(), bodies.end(), X,
                             [](const BodyData& d, double x) { return d.b < x; });
  const int j = static_cast<int>(it - bodies.begin());
  if (j < nb && X >= bodies[j].a) return j;
  if (j < nb && bodies[j].a - X <= 1e-12 * (bodies[j].b - bodies[j].a)) return j;
  if (j > 0 && X - bodies[j - 1].b <= 1e-12 * (bodies[j - 1].b - bodies[j - 1].a)) return j - 1;
  throw std::out_of_range(fmt::format(
      "exact solution: X = {} m is not inside any body (bodies span [{}, {}] m, {} bodies)", X,
      bodies.front().a, bodies.back().b, nb));
}

double ExactSolution::Impl::evaluate(int j, Field f, double X, double t) const {
  const BodyData& d = bodies[j];
  X = std::clamp(X, d.a, d.b);
  const double R = d.R.at(t - (X - d.a) / d.c);  // (2)
  const double L = d.L.at(t - (d.b - X) / d.c);
  return f == Field::velocity ? (L - R) / (2.0 * d.Z) : 0.5 * (L + R);  // (1)
}

std::pair<double, double> ExactSolution::Impl::integrals(int j, double x1, double x2, double t,
                                                         bool squared) const {
  const BodyData& d = bodies[j];
  // X -> tau of (2): dX = -c dtau for R, +c dtau for L.
  const double iR = d.c * d.R.integral(t - (x2 - d.a) / d.c, t - (x1 - d.a) / d.c, squared);
  const double iL = d.c * d.L.integral(t - (d.b - x1) / d.c, t - (d.b - x2) / d.c, squared);
  return {iR, iL};
}

Profile ExactSolution::Impl::profile(int j, Field f, double t) const {
  const BodyData& d = bodies[j];
  std::vector<double> pos;
  // Fronts strictly inside the body: emission times in (t - T, t).
  auto collect = [&](const History& h, bool right_going) {
    const auto& tau = h.times();
    auto lo = std::upper_bound(tau.begin(), tau.end(), t - d.T);
    auto hi = std::lower_bound(tau.begin(), tau.end(), t);
    for (auto it = lo; it < hi; ++it) {
      const double s = d.c * (t - *it);
      pos.push_back(right_going ? d.a + s : d.b - s);
    }
  };
  collect(d.R, true);
  collect(d.L, false);
  std::sort(pos.begin(), pos.end());
  Profile p;
  p.x.push_back(d.a);
  for (double x : pos) {
    if (x - p.x.back() > d.xtol && d.b - x > d.xtol) p.x.push_back(x);  // merge coincident
  }
  p.x.push_back(d.b);
  for (std::size_t i = 0; i + 1 < p.x.size(); ++i) {
    p.value.push_back(evaluate(j, f, 0.5 * (p.x[i] + p.x[i + 1]), t));
  }
  return p;
}

// ---------------------------------------------------------------------------------------------

ExactSolution::ExactSolution(const Scene& scene) {
  if (!scene.all_linear()) {
    throw InputError(fmt::format(
        "exact solution: scene '{}' has a non-linear material; exact solutions exist only for "
        "linear_elastic",
        scene.name));
  }
  impl_ = std::make_shared<Impl>(scene);
}

void ExactSolution::extend_to(double t) const { impl_->extend_to(t); }

std::size_t ExactSolution::front_count() const { return impl_->fronts; }

double ExactSolution::value(Field f, double X, double t) const {
  impl_->extend_to(t);
  return impl_->evaluate(impl_->locate(X), f, X, t);
}

double ExactSolution::average(Field f, double a, double b, double t) const {
  if (!(b > a)) {
    throw std::invalid_argument(fmt::format("exact solution: average over [{}, {}] needs a < b", a, b));
  }
  impl_->extend_to(t);
  double sum = 0, covered = 0;
  for (int j = 0; j < static_cast<int>(impl_->bodies.size()); ++j) {
    const BodyData& d = impl_->bodies[j];
    const double x1 = std::max(a, d.a), x2 = std::min(b, d.b);
    if (!(x2 > x1)) continue;
    const auto [iR, iL] = impl_->integrals(j, x1, x2, t, false);
    sum += f == Field::velocity ? (iL - iR) / (2.0 * d.Z) : 0.5 * (iL + iR);  // (1)
    covered += x2 - x1;
  }
  if (!(covered > 0)) {
    throw std::out_of_range(fmt::format("exact solution: [{}, {}] m covers no body", a, b));
  }
  return sum / covered;
}

double ExactSolution::position(double X, double t) const {
  impl_->extend_to(t);
  const int j = impl_->locate(X);
  const BodyData& d = impl_->bodies[j];
  X = std::clamp(X, d.a, d.b);
  // integral_0^t R(X, t') dt' = integral over tau in [-s, t - s] of hR, s = (X - a)/c; same for L.
  const double sR = (X - d.a) / d.c, sL = (d.b - X) / d.c;
  const double iR = d.R.integral(-sR, t - sR, false);
  const double iL = d.L.integral(-sL, t - sL, false);
  return X + (iL - iR) / (2.0 * d.Z);  // (1): displacement = integral of v, m
}

std::vector<Jump> ExactSolution::jumps(Field f, double t) const {
  impl_->extend_to(t);
  std::vector<Jump> out;
  double largest = 0;
  for (int j = 0; j < static_cast<int>(impl_->bodies.size()); ++j) {
    const Profile p = impl_->profile(j, f, t);
    for (std::size_t i = 1; i + 1 < p.x.size(); ++i) {
      out.push_back(Jump{p.x[i], p.value[i - 1], p.value[i]});
      largest = std::max(largest, std::abs(p.value[i] - p.value[i - 1]));
    }
  }
  // Bodies are ordered and each profile is sorted: `out` is sorted by X.
  std::erase_if(out, [&](const Jump& jp) {
    const double size = std::abs(jp.right - jp.left);
    return size == 0 || size < 1e-12 * largest;
  });
  return out;
}

double ExactSolution::largest_interface_jump(Field f, double t) const {
  impl_->extend_to(t);
  double largest = 0;
  for (int j = 0; j + 1 < static_cast<int>(impl_->bodies.size()); ++j) {
    const Profile l = impl_->profile(j, f, t), r = impl_->profile(j + 1, f, t);
    if (!l.value.empty() && !r.value.empty())
      largest = std::max(largest, std::abs(r.value.front() - l.value.back()));
  }
  return largest;
}

std::pair<double, double> ExactSolution::range(Field f, double t) const {
  impl_->extend_to(t);
  double lo = kInf, hi = -kInf;
  for (int j = 0; j < static_cast<int>(impl_->bodies.size()); ++j) {
    for (double v : impl_->profile(j, f, t).value) {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  return {lo, hi};
}

double ExactSolution::momentum(double t) const {
  impl_->extend_to(t);
  double p = 0;
  for (int j = 0; j < static_cast<int>(impl_->bodies.size()); ++j) {
    const BodyData& d = impl_->bodies[j];
    const auto [iR, iL] = impl_->integrals(j, d.a, d.b, t, false);
    p += (iL - iR) / (2.0 * d.c);  // rho0 v = rho0 (L - R)/(2 Z) = (L - R)/(2 c), Pa s
  }
  return p;
}

double ExactSolution::energy(double t) const {
  impl_->extend_to(t);
  double e = 0;
  for (int j = 0; j < static_cast<int>(impl_->bodies.size()); ++j) {
    const BodyData& d = impl_->bodies[j];
    const auto [iR2, iL2] = impl_->integrals(j, d.a, d.b, t, true);
    // 0.5 rho0 v^2 + 0.5 sigma^2 / M = ((L - R)^2 + (L + R)^2) / (8 M) = (L^2 + R^2) / (4 M),
    // using rho0 / Z^2 = 1 / M; J/m^3, integrated over X: J/m^2.
    e += (iL2 + iR2) / (4.0 * d.M);
  }
  return e;
}

double ExactSolution::gap(int b, double t) const {
  if (b < 0 || b >= static_cast<int>(impl_->interfaces.size())) {
    throw std::out_of_range(fmt::format("exact solution: no interface {} (the scene has {})", b,
                                        impl_->interfaces.size()));
  }
  impl_->extend_to(t);
  return impl_->interfaces[b].gap_at(t);
}

}  // namespace fctlab
