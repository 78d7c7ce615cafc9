#pragma once
// Exact solution of a scene of linear-elastic bodies in uniaxial strain (linear acoustics in
// the reference coordinate X):
//     rho0(X) dv/dt = d sigma/dX,     d sigma/dt = M(X) dv/dX,     M = K + 4G/3,
// with piecewise-constant impedance Z = rho0 c, c = sqrt(M / rho0), stress positive in tension.
// Initial state: each body at its own uniform velocity, stress free. Ends: free (sigma = 0),
// fixed (v = 0) or velocity-driven (v = V). Interfaces: bonded (v and sigma continuous) or
// separable (carries compression only: it opens when it would carry tension, both faces are then
// free, and it closes again when the gap, the integral of the face-velocity difference, shuts).
// Bodies may start apart; the gap closes at the time the faces meet.
//
// The solution is piecewise constant in X at every t. It is computed by tracking every wave
// front (characteristic) with its jump through reflections and transmissions at interfaces
// and ends (event-driven method of characteristics; the exact Riemann solution at each
// interface), so it is exact up to round-off, at any time.
#include <cstddef>
#include <memory>
#include <utility>
#include <stdexcept>
#include <vector>

#include "core/scene.hpp"

namespace fctlab {

enum class Field { velocity, stress };

/// A discontinuity of the exact solution at time t.
struct Jump {
  double X = 0;      ///< reference position, m
  double left = 0;   ///< value just left of X
  double right = 0;  ///< value just right of X
};

/// Thrown by the queries of ExactSolution when tracking the waves up to the asked time would
/// take more fronts than the budget (a scene of bonded layers that reverberates for thousands
/// of transits): the exact solution is a diagnostic, so a run drops it and goes on (core/run).
class ExactTooCostly : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class ExactSolution {
 public:
  /// Throws InputError when the scene has a non-linear material (no exact solution).
  explicit ExactSolution(const Scene& scene);
  static bool available(const Scene& scene) { return scene.all_linear(); }

  /// Point value at reference position X inside a body at time t (s). At a discontinuity the
  /// value is that of either side (either is acceptable: it is a set of measure zero).
  double value(Field f, double X, double t) const;
  double velocity(double X, double t) const { return value(Field::velocity, X, t); }
  double stress(double X, double t) const { return value(Field::stress, X, t); }
  /// Mean of the field over the reference interval [a, b] (a < b, inside one body, or
  /// spanning bodies), exact for the piecewise-constant solution.
  double average(Field f, double a, double b, double t) const;
  /// Current position of the material point X, m: X + integral of v over time.
  double position(double X, double t) const;
  /// Every discontinuity of the field at time t (those with |jump| below 1e-12 of the
  /// largest are omitted), sorted by X.
  std::vector<Jump> jumps(Field f, double t) const;
  /// The largest difference of the field across the interfaces of adjacent bodies at time t
  /// (the end value of one against the start value of the next; 0 for one body): a jump of
  /// the field over the reference length that jumps() leaves out (it lists fronts inside
  /// bodies), e.g. a light flyer rebounding at -50 m/s from a target at rest.
  double largest_interface_jump(Field f, double t) const;
  /// Minimum and maximum of the field over all bodies at time t.
  std::pair<double, double> range(Field f, double t) const;
  /// Total momentum (Pa s) and energy (J/m^2, kinetic + strain) per unit area at time t.
  double momentum(double t) const;
  double energy(double t) const;
  /// Gap between bodies b and b+1 at time t, m (0 while in contact).
  double gap(int b, double t) const;

  /// Computes the wave pattern up to time t (s). Every query calls it; calling it once with
  /// the last time of interest moves the whole cost to one place. Throws ExactTooCostly past
  /// the budget of wave fronts (200-350 MB measured); query it no more after that. The
  /// solution is extended lazily and cached (not thread-safe; copies share the cache).
  void extend_to(double t) const;
  /// Number of wave fronts emitted so far at ends and interfaces (a cost measure).
  std::size_t front_count() const;

 private:
  struct Impl;
  // Shallow-const: the const queries extend the cached wave pattern in place.
  std::shared_ptr<Impl> impl_;
};

}  // namespace fctlab
