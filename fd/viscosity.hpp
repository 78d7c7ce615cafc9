#pragma once
// von Neumann-Richtmyer artificial viscosity for the staggered FD grid (von Neumann &
// Richtmyer 1950, quadratic term; Landshoff 1955, linear term; the form of Wilkins 1980 and of
// the hydrocodes' bulk viscosity):
//
//   q_j = rho_j ( c_Q^2 dX^2 (dv/dX)^2 - c_L c_j dX dv/dX )   if dv/dX < 0 (compression),
//   q_j = 0                                                   otherwise,
//
// with dX dv/dX = v_{j+1} - v_j the velocity jump across cell j (m/s), rho_j the current
// density rho0 dX / (x_{j+1} - x_j) (kg/m^3) and c_j the wave speed (m/s). q is a pressure
// (Pa, positive in compression); it enters the momentum equation only, as sigma - q
// (stress positive in tension), never the stress update.
//
// Keys (method.viscosity, read only when stabilisation includes viscosity): alpha = c_L,
// beta = c_Q, the names SPH uses for Monaghan's coefficients. Defaults, chosen for this solver
// (Monaghan's 1 and 2 are SPH values; here c_L = 1 would smear a front over ~30 cells in 10 us):
//   c_L = 0.3   the linear term is what damps a weak (acoustic) front: for a 50 m/s impact on
//               steel the quadratic term is c_Q^2 |dv| / (c_L c) ~ 3 % of it. Measured on the
//               flyer scene at spacing 1.25e-4 m (leapfrog, Courant 0.25 to 0.9): c_L = 0.3
//               keeps the velocity over/undershoot below 0.1 % of the jump (0.2: up to 0.7 %;
//               the hydrocode default 0.06 of LS-DYNA's Q2: 5 %), at an L1 error of 0.8 % of the
//               impact speed at 10 us (FCT with eta = 1/8: 0.9 %). tests/test_fd.cpp checks it.
//   c_Q = 1.5   the usual hydrocode value (LS-DYNA's Q1), for strong compressions; it hardly
//               matters for elastic waves.
//
// Explicit step limit. Linearised about a compressing cell, q = -rho b dv with
// b = c_L c + 2 c_Q^2 |dv| (m/s). A von Neumann analysis of the symplectic-Euler (staggered
// leapfrog) update with this viscous term (v: forward Euler in q, sigma: with the new v) gives
// the amplification matrix with determinant 1 - 4 mu s and trace 2 - 4 mu s - 4 lambda^2 s,
// s = sin^2(k dX / 2), lambda = c dt / dX, mu = b dt / dX; stability needs
// lambda^2 + 2 mu <= 1, i.e.
//   dt <= dX / (b + sqrt(b^2 + c^2))
// (the classic hydrocode limit). It is below dX / c whenever b > 0.
#include <cmath>

#include "core/params.hpp"

namespace fctlab::fd {

struct VnrViscosity {
  double linear = 0.3;     ///< c_L (key alpha), dimensionless
  double quadratic = 1.5;  ///< c_Q (key beta), dimensionless

  /// Reads method.viscosity (only call it when the stabilisation includes viscosity).
  static VnrViscosity read(Params& method);

  /// q in Pa for current density rho (kg/m^3), wave speed c (m/s), velocity jump dv (m/s).
  double q(double rho, double c, double dv) const {
    const double d = dv < 0 ? dv : 0.0;  // compression only
    return rho * (quadratic * quadratic * d * d - linear * c * d);
  }
  /// The largest stable step of one cell (s) at Courant number 1: dX / (b + sqrt(b^2 + c^2)),
  /// b = (rho / rho0) (c_L c + 2 c_Q^2 |dv|) in compression, b = 0 otherwise, where it is
  /// dX / c: in binary floating point with rounding to nearest sqrt(fl(c^2)) = c exactly (no
  /// overflow or underflow: c is a wave speed), so 0 + sqrt(0 + c^2) = c. Written without a
  /// branch (both pieces computed, b selected), so that the per-step loop over the cells
  /// vectorises (StaggeredFd::max_stable_dt); a dv that is NaN gives b = 0, dX / c, as the
  /// earlier `if (!(dv < 0)) return dX / c` did (tests/test_fd.cpp compares the two bitwise).
  /// dX in m, c in m/s, dv in m/s.
  double stable_dt(double dX, double c, double rho_over_rho0, double dv) const {
    const double b_compress = rho_over_rho0 * (linear * c + 2.0 * quadratic * quadratic * (-dv));
    const double b = dv < 0 ? b_compress : 0.0;  // m/s
    return dX / (b + std::sqrt(b * b + c * c));  // lambda^2 + 2 mu <= 1 (header)
  }
};

}  // namespace fctlab::fd
