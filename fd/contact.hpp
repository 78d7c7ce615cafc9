#pragma once
// Contact at separable interfaces of the staggered FD grid: the interface carries compression
// only (CONTRACT.md, `interfaces: separable`).
//
// Each body has its own end node; at the interface between bodies b and b+1 they form a pair
// (L = last node of b, mass m_L; R = first node of b+1, mass m_R), with the gap g = x_R - x_L.
// The geometric contact rule is
//
//   in contact  <=>  g <= 0  and  v_R - v_L <= 0   (touching, and not already moving apart),
//
// together with the tension test of (b) below (a pair in contact whose interface stress
// sigma_I would be tensile separates), evaluated at step boundaries only: on the initial
// state (after (a)) and after every accepted step (after (c)), and kept as a per-pair status
// for every stage of the next step. Why not on every stage state: right after an impact g = 0,
// v_R = v_L and sigma_I = 0 exactly, so both tests sit on their switches, and the perturbed
// states of an implicit method's Newton-Krylov solve (difference quotients
// J v ~ (f(y + s v) - f(y)) / s) flip them at random: measured, 6 DIRK tables then failed to
// converge on the first step of the flyer scene. The price: a contact that turns tensile
// during a step opens at the end of that step (one step late; the SPH contact,
// sph/contact.hpp, keeps its status between steps in the same way). Before the first status
// update (a right-hand side on a state that did not come from initial_state) both tests are
// evaluated on the state itself, as (b) describes.
//
// The algorithm has three places:
//   (a) initial_state -> impact_at_start(): touching pairs (g = 0) that approach (v_L > v_R)
//       impact at t = 0: both nodes get the momentum-averaged velocity
//       v = (m_L v_L + m_R v_R) / (m_L + m_R)    (perfectly inelastic, momentum exact).
//   (b) rhs, kick part -> resolve() after the node forces are assembled, apply() after they are
//       divided by the masses. With F_L = -sigma_L (the only force on L from its own cell) and
//       F_R = +sigma_R (sigma including the artificial viscosity), a pair in contact moving as
//       one node would carry the interface stress (tension positive)
//           sigma_I = (m_L F_R - m_R F_L) / (m_L + m_R)
//       (from m_L a = sigma_I - sigma_L, m_R a = sigma_R - sigma_I with one a).
//       * sigma_I <= 0 (compression or none): the pair acts as one node with the combined mass
//         and both cells' stresses, a_L = a_R = (F_L + F_R) / (m_L + m_R): compression is
//         transmitted, momentum is conserved exactly, and the nodes keep equal x and v;
//       * sigma_I > 0 (the contact would carry tension): the pair separates; each node feels
//         only its own cell (a free face), a_L = F_L / m_L, a_R = F_R / m_R, and then
//         a_R - a_L = sigma_I (m_L + m_R) / (m_L m_R) > 0, so the gap opens.
//       Pairs that are apart feel only their own cells (free faces).
//   (c) post_step -> enforce(), after FCT: every pair with g <= 0 is merged (a gap that
//       closed during the step; a pair closed for the whole step FCT filters as one node,
//       fct_chains in staggered_fd.cpp, and leaves it one), but for a pair released by the
//       tension test at the step's start that still touches and moves apart (v_R > v_L):
//       forward Euler moves x with the step's old, equal velocities, so such a pair touches
//       at the end of its first step apart, and merging it glued the bodies for good.
//       "Moving apart" there is v_R - v_L above 1e-10 of the scene's velocity scale: a pair
//       touching at rest is released and separated by round-off alone (sigma_I and v_R - v_L
//       a few ulps above 0), and left apart, its two free faces amplified that round-off at
//       Courant number 1 (FdExactness.LeapfrogAtCourantOne...: 1e237 m/s).
//       inelastically: v_L = v_R = the momentum average, x_L = x_R = the mass-weighted average
//       position (momentum and centre of mass exact), and the cells of L and R take the strain
//       of that move in their stress. This is where bodies that were apart come
//       into contact (the closing time is resolved to one step, the penetration is at most
//       dt |v_L - v_R|), and it keeps FCT from separating bodies in contact.
#include <cstddef>
#include <span>
#include <vector>

#include "fd/staggered_grid.hpp"

namespace fctlab::fd {

class SeparableContact {
 public:
  SeparableContact() = default;
  explicit SeparableContact(std::vector<ContactPair> pairs);

  bool empty() const { return pairs_.empty(); }
  std::size_t size() const { return pairs_.size(); }
  const ContactPair& pair(std::size_t k) const { return pairs_[k]; }

  /// g = x_R - x_L of pair k, m.
  double gap(std::size_t k, std::span<const double> x) const {
    return x[pairs_[k].right_node] - x[pairs_[k].left_node];
  }
  /// The contact rule above.
  bool in_contact(std::size_t k, std::span<const double> x, std::span<const double> v) const;

  /// (a) Impact of touching, approaching pairs at t = 0 (v is changed).
  void impact_at_start(std::span<const double> x, std::span<double> v) const;
  /// The contact status of every pair for the stages of the next step: the rule above and,
  /// for pairs in contact, the tension test of (b) with F_L = -sigma_eff(left_cell) and
  /// F_R = +sigma_eff(right_cell) (sigma_eff(j): cell j's stress including the artificial
  /// viscosity, Pa).
  template <class SigmaEff>
  void update_status(std::span<const double> x, std::span<const double> v, SigmaEff&& sigma_eff) const {
    for (std::size_t k = 0; k < pairs_.size(); ++k) {
      const ContactPair& p = pairs_[k];
      bool contact = in_contact(k, x, v);
      bool tension = false;
      if (contact) {
        tension = interface_stress(p, -sigma_eff(p.left_cell), sigma_eff(p.right_cell)) > 0;
        contact = !tension;
      }
      status_[k] = contact ? 1 : 0;
      released_[k] = tension;
    }
  }
  /// (b) The stress the contact would carry if L and R moved as one node, Pa, tension > 0,
  /// from the node forces F_L = -sigma of L's cell and F_R = +sigma of R's cell (Pa).
  static double interface_stress(const ContactPair& p, double fl, double fr) {
    return (p.left_mass * fr - p.right_mass * fl) / (p.left_mass + p.right_mass);
  }
  /// The status in use: 1 in contact, 0 apart, -1 not yet decided (rule on each state).
  int status(std::size_t k) const { return status_[k]; }
  /// (b) first half: decide from the assembled node forces (N/m^2, before division by mass).
  void resolve(std::span<const double> x, std::span<const double> v,
               std::span<const double> force);
  /// (b) second half: overwrite the accelerations (m/s^2) of the pairs that move as one node.
  void apply(std::span<double> accel) const;
  /// (c) Merge every pair with g <= 0 but the released ones moving apart (above); returns
  /// the number of pairs changed. `sigma` are the cells' stresses (Pa), cell_M and cell_dX
  /// their constrained moduli (Pa) and reference lengths (m): the two cells whose end node the
  /// merge moves take the stress of that change of length, sigma += M (change of dx) / dX, so
  /// that stress and strain still agree there.
  int enforce(std::span<double> x, std::span<double> v, std::span<double> sigma,
              std::span<const double> cell_M, std::span<const double> cell_dX) const;
  /// The scene's velocity scale (Scene::velocity_scale, m/s): a released pair moves apart in
  /// enforce() when v_R - v_L exceeds 1e-10 of it (round-off is about 1e-16 of it).
  void set_velocity_scale(double scale) { apart_speed_ = 1e-10 * scale; }

 private:
  std::vector<ContactPair> pairs_;
  std::vector<double> merged_accel_;  ///< per pair: the common acceleration, or NaN (apart)
  /// Per pair: 1 in contact, 0 apart, -1 undecided. Mutable: set by initial_state (const).
  mutable std::vector<signed char> status_;
  /// Per pair: apart in this step because the touching pair would carry tension (the
  /// tension test of (b)), not because it was already moving apart; enforce() leaves such a
  /// pair to open though it still touches (forward Euler, (c)).
  mutable std::vector<char> released_;
  double apart_speed_ = 0;  ///< m/s, set_velocity_scale
};

}  // namespace fctlab::fd
