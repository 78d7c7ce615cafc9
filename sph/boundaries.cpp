#include "sph/boundaries.hpp"

#include <algorithm>
#include <cmath>

#include "sph/kernel.hpp"

namespace fctlab::sph {

GhostSet::GhostSet(Side side, Rule rule, const BodyParticles& body, int body_index, int interface,
                   double wall_X, double wall_velocity)
    : side_(side),
      rule_(rule),
      body_(body_index),
      interface_(interface),
      face_(side == Side::left ? body.first : body.last()),
      wall_X_(wall_X),
      wall_velocity_(wall_velocity) {
  // Enough mirrors to cover the support 2h of the face particles, plus one for compression.
  const int need = static_cast<int>(std::ceil(Kernel::support * body.h / body.dx - 1e-9)) + 1;
  count_ = std::min(need, static_cast<int>(body.count));
  const auto n = static_cast<std::size_t>(count_);
  for (auto* a : {&x, &v, &sigma, &rho, &mass, &volume, &L, &depth}) a->assign(n, 0.0);
  for (auto* a : {&r, &h, &inv_h, &dw}) a->assign(n * n, 0.0);
  for (std::size_t k = 0; k < n * n; ++k) {  // one body: one smoothing length
    h[k] = body.h;            // m
    inv_h[k] = 1.0 / body.h;  // 1/m
  }
  std::fill(L.begin(), L.end(), 1.0);
}

void GhostSet::update(double t, std::span<const double> xr, std::span<const double> vr,
                      std::span<const double> sr, std::span<const double> rhor,
                      std::span<const double> mr) {
  if (rule_ == Rule::free_surface) {
    // The face of the face particle: half its current volume m/rho beyond its centre.
    const double half = 0.5 * mr[face_] / rhor[face_];
    surface_ = side_ == Side::left ? xr[face_] - half : xr[face_] + half;
  } else {
    surface_ = wall_X_ + wall_velocity_ * t;  // the wall moves with its prescribed velocity
  }
  for (int k = 0; k < count_; ++k) {
    const std::size_t s = source(k);
    const auto kk = static_cast<std::size_t>(k);
    x[kk] = 2.0 * surface_ - xr[s];
    depth[kk] = sign() * (xr[s] - surface_);
    rho[kk] = rhor[s];
    mass[kk] = mr[s];
    volume[kk] = mr[s] / rhor[s];
    if (rule_ == Rule::free_surface) {
      v[kk] = vr[s];       // even: no spurious dv/dx at the face
      sigma[kk] = -sr[s];  // odd: the interpolated stress vanishes at x_s
    } else {
      v[kk] = 2.0 * wall_velocity_ - vr[s];  // odd about the wall velocity
      sigma[kk] = sr[s];                     // even: no spurious stress gradient
    }
  }
}

}  // namespace fctlab::sph
