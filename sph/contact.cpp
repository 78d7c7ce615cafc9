#include "sph/contact.hpp"

#include <algorithm>

namespace fctlab::sph {

double Contact::gap(const Particles& p, std::size_t k, std::span<const double> x,
                    std::span<const double> rho) {
  const std::size_t a = p.bodies[k].last();
  const std::size_t b = p.bodies[k + 1].first;
  const double face_a = x[a] + 0.5 * p.mass[a] / rho[a];  // right face of A, m
  const double face_b = x[b] - 0.5 * p.mass[b] / rho[b];  // left face of B, m
  return face_b - face_a;
}

void Contact::init(const Particles& p, std::span<const double> x, std::span<const double> rho) {
  interfaces_.clear();
  for (std::size_t k = 0; k + 1 < p.bodies.size(); ++k) {
    Interface f;
    f.left_body = static_cast<int>(k);
    const double tol = 1e-9 * std::min(p.bodies[k].dx, p.bodies[k + 1].dx);
    // Touching faces that move apart (left body slower than the right one) carry no
    // compression: the interface starts open, as the exact solution's does (closed, the first
    // step made tension and a spurious pulse of about 1 % of Z v before it opened; found by
    // fuzzing).
    const bool separating = p.bodies[k].velocity < p.bodies[k + 1].velocity;
    f.closed = gap(p, k, x, rho) <= tol && !separating;
    interfaces_.push_back(f);
  }
}

bool Contact::update(const Particles& p, std::span<const double> x, std::span<const double> v,
                     std::span<const double> sigma, std::span<const double> rho) {
  bool changed = false;
  for (std::size_t k = 0; k < interfaces_.size(); ++k) {
    Interface& f = interfaces_[k];
    if (f.closed) {
      // The interface stress of the acoustic Riemann problem between the two face particles'
      // stresses: each side weighted by the other's impedance, so that at a stiffness jump the
      // soft side, whose stress the stiff one must match, decides. The plain mean let the stiff
      // side's ringing open the interface: pure SPH of magnesium on tungsten (impedance ratio
      // 11) opened and closed it 13 times under compression and gained 24 % energy where the
      // bonded scene gains 0.1 % (a sweep of unseen scenes, 2026-12-18). For one material it
      // is the mean. (The Riemann solution's velocity term, z_a z_b (v_b - v_a) / (z_a + z_b),
      // is left out: while closed the faces' velocity difference is the scheme's noise, and
      // with it the flyer's separation moved and the paper comparison's SPH curves with it.)
      const std::size_t a = p.bodies[k].last(), b = p.bodies[k + 1].first;
      const double za = p.bodies[k].rho0 * p.bodies[k].c;  // impedances, Pa s/m
      const double zb = p.bodies[k + 1].rho0 * p.bodies[k + 1].c;
      const double sigma_i = (zb * sigma[a] + za * sigma[b]) / (za + zb);  // Pa
      if (sigma_i > 0.0) {  // tension: the interface opens
        f.closed = false;
        ++f.openings;
        changed = true;
      }
    } else if (gap(p, k, x, rho) <= 0.0 &&
               v[p.bodies[k].last()] > v[p.bodies[k + 1].first]) {  // the faces meet: contact
      f.closed = true;
      ++f.closings;
      changed = true;
    }
  }
  return changed;
}

}  // namespace fctlab::sph
