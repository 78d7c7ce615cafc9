#pragma once
// Contact at separable interfaces (CONTRACT.md: "separable (carries compression only)").
//
// Scheme. An interface between bodies A (left) and B (right) is either
//   closed: the two bodies form one continuous particle set, exactly as if bonded: the
//           kernel pairs across the interface are active (with h_ij = (h_i + h_j)/2 and each
//           particle's own mass and density), and the faces have no ghosts; or
//   open:   no pair crosses the interface; each face is a free surface with its own ghost set
//           (sph/boundaries.hpp), so each body sees sigma = 0 at its face.
// The state changes once per accepted step (in post_step, never inside a right-hand side, so
// that multi-stage integrators see one smooth operator within a step):
//   closed -> open  when the interface would carry tension: sigma_I > 0, where
//                   sigma_I = (Z_b sigma_a + Z_a sigma_b) / (Z_a + Z_b) is the interface
//                   stress of the acoustic Riemann problem between the stresses of the two face
//                   particles a (last of A) and b (first of B), Z = rho0 c of each body (the
//                   mean for one material; contact.cpp says why the velocity term is left out);
//   open -> closed  when the faces meet: gap = (x_b - V_b/2) - (x_a + V_a/2) <= 0, with the
//                   current particle volumes V = m / rho.
// Initially an interface is closed when the faces touch (gap <= 1e-9 dx) and do not move
// apart (initial velocity of the left body >= that of the right one), and open otherwise.
// There is no penalty force: while closed, the interface is the continuum; while open the faces
// are free, and they can only close again by moving into each other.
#include <cstddef>
#include <span>
#include <vector>

#include "sph/particles.hpp"

namespace fctlab::sph {

class Contact {
 public:
  struct Interface {
    int left_body = 0;     ///< the interface lies between left_body and left_body + 1
    bool closed = true;
    long openings = 0, closings = 0;
  };

  /// One interface per pair of neighbouring bodies (all separable).
  void init(const Particles& p, std::span<const double> x, std::span<const double> rho);
  /// Applies the rules above to the state after a step; true when any interface changed.
  bool update(const Particles& p, std::span<const double> x, std::span<const double> v,
              std::span<const double> sigma, std::span<const double> rho);

  const std::vector<Interface>& interfaces() const { return interfaces_; }
  bool closed(std::size_t k) const { return interfaces_[k].closed; }
  /// Current gap of interface k, m (negative: overlap).
  static double gap(const Particles& p, std::size_t k, std::span<const double> x,
                    std::span<const double> rho);

 private:
  std::vector<Interface> interfaces_;
};

}  // namespace fctlab::sph
