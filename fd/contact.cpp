#include "fd/contact.hpp"

#include <cmath>
#include <limits>

namespace fctlab::fd {

SeparableContact::SeparableContact(std::vector<ContactPair> pairs)
    : pairs_(std::move(pairs)),
      merged_accel_(pairs_.size(), std::numeric_limits<double>::quiet_NaN()),
      status_(pairs_.size(), -1),
      released_(pairs_.size(), 0) {}


bool SeparableContact::in_contact(std::size_t k, std::span<const double> x,
                                  std::span<const double> v) const {
  const ContactPair& p = pairs_[k];
  return gap(k, x) <= 0 && v[p.right_node] - v[p.left_node] <= 0;
}

void SeparableContact::impact_at_start(std::span<const double> x, std::span<double> v) const {
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const ContactPair& p = pairs_[k];
    double& vl = v[p.left_node];
    double& vr = v[p.right_node];
    if (gap(k, x) <= 0 && vl > vr) {
      // (a) inelastic impact: momentum average of the two end nodes.
      const double vm = (p.left_mass * vl + p.right_mass * vr) / (p.left_mass + p.right_mass);
      vl = vm;
      vr = vm;
    }
  }
}

void SeparableContact::resolve(std::span<const double> x, std::span<const double> v,
                               std::span<const double> force) {
  constexpr double kApart = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const ContactPair& p = pairs_[k];
    merged_accel_[k] = kApart;
    const double fl = force[p.left_node];   // = -sigma of L's cell, Pa
    const double fr = force[p.right_node];  // = +sigma of R's cell, Pa
    bool touching;
    if (status_[k] >= 0) {
      touching = status_[k] == 1;  // decided at the start of the step (header)
    } else {
      touching = in_contact(k, x, v) && interface_stress(p, fl, fr) <= 0;
    }
    if (touching) merged_accel_[k] = (fl + fr) / (p.left_mass + p.right_mass);  // one node, m/s^2
  }
}

void SeparableContact::apply(std::span<double> accel) const {
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    if (std::isnan(merged_accel_[k])) continue;  // apart or separating: free faces
    accel[pairs_[k].left_node] = merged_accel_[k];
    accel[pairs_[k].right_node] = merged_accel_[k];
  }
}

int SeparableContact::enforce(std::span<double> x, std::span<double> v, std::span<double> sigma,
                              std::span<const double> cell_M,
                              std::span<const double> cell_dX) const {
  int changed = 0;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const ContactPair& p = pairs_[k];
    // Released by the tension test, still touching and moving apart: left to open (header,
    // (c): forward Euler's x moves with the step's old, equal velocities).
    const double g = gap(k, x);
    if (g > 0 || (g == 0 && released_[k] && v[p.right_node] - v[p.left_node] > apart_speed_)) {
      continue;
    }
    double& xl = x[p.left_node];
    double& xr = x[p.right_node];
    double& vl = v[p.left_node];
    double& vr = v[p.right_node];
    if (xl == xr && vl == vr) continue;  // already one node: leave it bit for bit
    // (c) inelastic merge: momentum and centre of mass conserved.
    const double msum = p.left_mass + p.right_mass;
    if (vl != vr) {
      const double vm = (p.left_mass * vl + p.right_mass * vr) / msum;  // m/s
      vl = vm;
      vr = vm;
    }
    if (xl != xr) {
      const double xm = (p.left_mass * xl + p.right_mass * xr) / msum;  // m
      // The leapfrog keeps sigma / M - (dx / dX - 1) of every cell as it was (x and sigma
      // integrate the same velocities): the merge's move of L and R changes the length of
      // L's and R's cells, so their stresses take that strain too (the stress rate of the
      // linear elastic model, d sigma/dt = M d(dx/dX)/dt, CONTRACT.md, applied to the jump;
      // its leapfrog form is StaggeredFd::drift's). Without it, after a gap closed the two
      // cells' stress disagreed with their length by about Z v cfl, at every spacing (287 MPa
      // of 2.1 GPa, an aluminium flyer at 200 m/s on titanium at cfl 0.4), and after the
      // bodies parted the flyer's end cell held 327 MPa of tension where the exact stress is
      // 0 (outside sweep 10).
      sigma[p.left_cell] += cell_M[p.left_cell] * (xm - xl) / cell_dX[p.left_cell];     // Pa
      sigma[p.right_cell] += cell_M[p.right_cell] * (xr - xm) / cell_dX[p.right_cell];  // Pa
      xl = xm;
      xr = xm;
    }
    ++changed;
  }
  return changed;
}

}  // namespace fctlab::fd
