#pragma once
// Boundaries by ghost (mirror) particles (DESIGN.md, Facts; after Libersky et al. 1993,
// Liu & Liu 2003, ch. 4). A ghost set mirrors the `count` particles nearest a body face across the
// face's surface position x_s: ghost k sits at 2 x_s - x_k and carries the mass, density and
// (for the gradient correction) the normalisation of particle k, so that the kernel sums of the
// particles near the face are complete. Its velocity and stress make the face condition hold
// for the SPH interpolant:
//   free surface (sigma = 0 at x_s):  sigma_g = -sigma_k (odd), v_g = v_k (even: dv/dx
//                                     continuous, not spuriously large);
//   prescribed velocity V (fixed: 0): v_g = 2V - v_k (odd about V), sigma_g = sigma_k (even).
// Free-surface ghosts carry no artificial viscosity (a free face takes no viscous traction).
// count = min(n_b, ceil(2h / dx_b) + 1) covers the kernel support of every particle near the
// face (a real particle i and a ghost k are (i + k + 1) dx_b apart).
#include <cstddef>
#include <span>
#include <vector>

#include "sph/particles.hpp"

namespace fctlab::sph {

class GhostSet {
 public:
  enum class Side { left, right };  ///< which face of the body: ghosts lie beyond it
  enum class Rule { free_surface, prescribed_velocity };

  /// interface: index of the separable interface this face belongs to, or -1 for an outer end.
  /// wall_X, wall_velocity: the wall's reference position (m) and velocity (m/s), for
  /// Rule::prescribed_velocity (x_wall(t) = wall_X + wall_velocity t).
  GhostSet(Side side, Rule rule, const BodyParticles& body, int body_index, int interface,
           double wall_X = 0, double wall_velocity = 0);

  Side side() const { return side_; }
  Rule rule() const { return rule_; }
  int body() const { return body_; }
  int interface() const { return interface_; }
  int count() const { return count_; }
  /// Index of the real particle that ghost k mirrors (k = 0 is the face particle).
  std::size_t source(int k) const {
    return side_ == Side::left ? face_ + static_cast<std::size_t>(k)
                               : face_ - static_cast<std::size_t>(k);
  }
  /// sign(x_real - x_ghost): +1 for ghosts left of the body, -1 right of it.
  double sign() const { return side_ == Side::left ? 1.0 : -1.0; }

  /// Fills the ghost state from the real particles at time t (s). O(count).
  void update(double t, std::span<const double> x, std::span<const double> v,
              std::span<const double> sigma, std::span<const double> rho,
              std::span<const double> mass);
  /// The mirror position x_s, m (set by update()).
  double surface() const { return surface_; }

  // Ghost state (size count), written by update(); L is written by the operator.
  // depth[k] = |x_k - x_s| of the mirrored particle k, so that the distance of real particle a
  // and ghost k is depth[a] + depth[k]: exactly symmetric in (a, k), which makes the ghost
  // forces of the symmetric form cancel to round-off (free ends conserve momentum).
  std::vector<double> x, v, sigma, rho, mass, volume, L, depth;
  // Scratch of the operator for the count x count (real, ghost) pairs; inv_h = 1 / h.
  std::vector<double> r, h, inv_h, dw;

 private:
  Side side_;
  Rule rule_;
  int body_, interface_;
  int count_;
  std::size_t face_;
  double wall_X_, wall_velocity_;
  double surface_ = 0;
};

}  // namespace fctlab::sph
