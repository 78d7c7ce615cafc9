#pragma once
// The geometry of the staggered Lagrangian grid (reference coordinate X): nodes carry the
// position x and velocity v, cells carry the stress sigma. Built once from the scene; every
// array the time loop reads is here, sized at construction.
//
// Numbering. Nodes and cells are numbered left to right over all bodies (chain order). Body b
// with n_b = max(4, round(length / spacing)) cells of length dX_b = length / n_b owns cells
// cell_begin .. cell_end-1 and nodes node_begin .. node_end-1 (n_b + 1 of them). Cell j lies
// between nodes left_node[j] and left_node[j] + 1.
//   * bonded interface: the two bodies share one node (its mass comes from both sides);
//   * separable interface: each body has its own end node (the contact pair, fd/contact.hpp).
//
// Lumped node masses (per unit area, kg/m^2): half of each adjacent cell's mass rho0 dX, so an
// end node of a body carries half a cell.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/scene.hpp"

namespace fctlab::fd {

/// The part of the grid that belongs to one body.
struct BodyGrid {
  int body = 0;
  std::size_t node_begin = 0, node_end = 0;  ///< [begin, end)
  std::size_t cell_begin = 0, cell_end = 0;  ///< [begin, end)
  double dX = 0;                              ///< reference cell length, m
  std::size_t cells() const { return cell_end - cell_begin; }
};

/// A node whose velocity an end condition holds (fixed: 0, velocity: V).
struct HeldNode {
  std::size_t node = 0;
  double velocity = 0;  ///< m/s
};

/// The two end nodes that meet at a separable interface: the left body's last node L and the
/// right body's first node R.
struct ContactPair {
  std::size_t left_node = 0, right_node = 0;
  std::size_t left_cell = 0, right_cell = 0;  ///< the cell of L (its left) and of R (its right)
  double left_mass = 0, right_mass = 0;  ///< lumped node masses, kg/m^2
};

/// One FCT segment: one per body when separable (StaggeredFd::post_step filters the chains on
/// either side of a closed contact as one), one for all bodies when bonded. The node range
/// leaves out held nodes, whose velocity FCT must not change.
struct FctChain {
  std::size_t node_begin = 0, node_end = 0;  ///< velocity chain [begin, end)
  std::size_t cell_begin = 0, cell_end = 0;  ///< stress chain [begin, end)
  double max_c_over_dX = 0;                  ///< 1/s: Courant number eps = dt * this
};

class StaggeredGrid {
 public:
  explicit StaggeredGrid(const Scene& scene);

  std::size_t nodes() const { return node_X.size(); }
  std::size_t cells() const { return cell_dX.size(); }

  std::vector<BodyGrid> bodies;
  std::vector<std::string> body_names;  ///< the scene's body names, by body index

  // Nodes.
  std::vector<double> node_X;    ///< reference position, m
  std::vector<double> node_mass; ///< lumped mass, kg/m^2
  std::vector<double> inv_mass;  ///< 1 / node_mass, m^2/kg
  std::vector<int> node_body;    ///< body the node belongs to (a shared bonded node: the left one)

  // Cells.
  std::vector<std::uint32_t> left_node;  ///< cell j spans nodes left_node[j], left_node[j] + 1
  std::vector<double> cell_dX;           ///< reference length, m
  std::vector<double> cell_rho0;         ///< reference density, kg/m^3
  std::vector<double> cell_M;            ///< constrained modulus K + 4G/3, Pa
  std::vector<double> cell_c;            ///< wave speed sqrt(M / rho0), m/s
  std::vector<double> cell_M_over_dX;    ///< Pa/m
  std::vector<double> cell_compliance;   ///< dX / M, m/Pa: FCT weight of the stress (strain sum)
  std::vector<int> cell_body;

  std::vector<HeldNode> held;            ///< at most the two outer ends
  std::vector<ContactPair> contacts;     ///< separable interfaces, left to right
  std::vector<FctChain> chains;          ///< FCT segments

  /// min over cells of dX / c, s: the step at Courant number 1 (c dt / dX = 1).
  double courant_one_dt() const { return courant_one_dt_; }

 private:
  double courant_one_dt_ = 0;
};

/// Calls f(a, b, max_c_over_dX) for each run of FCT chains a .. b that the contacts between
/// them join (closed(k): contact k, between chains k and k + 1, was closed in the step), with
/// the largest c / dX over the run (1/s): the chains FD and FV filter as one. A bonded grid has
/// one chain and no contacts, a separable one a chain per body.
template <class Closed, class F>
void for_each_joined_chains(const StaggeredGrid& grid, Closed&& closed, F&& f) {
  const std::vector<FctChain>& chains = grid.chains;
  for (std::size_t a = 0; a < chains.size();) {
    std::size_t b = a;
    double c_over_dX = chains[a].max_c_over_dX;
    while (b < grid.contacts.size() && closed(b)) {
      ++b;
      c_over_dX = std::max(c_over_dX, chains[b].max_c_over_dX);
    }
    f(a, b, c_over_dX);
    a = b + 1;
  }
}

/// Physical scales for the absolute tolerances of adaptive and implicit integrators
/// (Discretisation::tolerance_scales): node positions by the smallest cell (m), velocities by
/// the scene's velocity scale v (m/s), cell stresses by rho0 c v of their cell (Pa).
void fill_tolerance_scales(const StaggeredGrid& grid, double velocity_scale,
                           std::span<double> positions, std::span<double> velocities,
                           std::span<double> stresses);

/// The smallest current-to-reference cell length ratio J = dx / dX the Lagrangian solvers
/// accept. Below it (a compression of 99.9 %: strain -0.999, density 1000 rho0) the linear
/// elastic model has long stopped meaning anything, and with artificial viscosity, whose
/// stable step scales with J (fd/viscosity.cpp), the run would crawl towards J = 0 in ever
/// smaller steps instead of ending. J <= 0 is an inverted cell.
constexpr double kMinLengthRatio = 1e-3;

/// Throws the NumericalError for cell j whose J = `ratio` is below kMinLengthRatio (the
/// callers test it inline, once per cell and step): names the cell, its body, J and the time;
/// "collapsed" for 0 < J, "inverted" for J <= 0. `solver` prefixes the message.
[[noreturn]] void fail_length_ratio(const StaggeredGrid& grid, const char* solver, std::size_t j,
                                    double ratio, double t);

}  // namespace fctlab::fd
