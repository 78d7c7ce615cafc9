#include "fd/staggered_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/errors.hpp"

namespace fctlab::fd {

StaggeredGrid::StaggeredGrid(const Scene& scene) {
  const bool bonded = scene.interfaces == InterfaceKind::bonded;
  const double spacing = scene.method.spacing;  // m

  // 1. Numbering: cells per body, shared nodes at bonded interfaces.
  std::size_t n_nodes = 0, n_cells = 0;
  for (std::size_t b = 0; b < scene.bodies.size(); ++b) {
    const Body& body = scene.bodies[b];
    const long n = std::max(4L, std::lround(body.length() / spacing));
    BodyGrid g;
    g.body = static_cast<int>(b);
    g.dX = body.length() / static_cast<double>(n);
    g.cell_begin = n_cells;
    g.cell_end = n_cells + static_cast<std::size_t>(n);
    g.node_begin = (b > 0 && bonded) ? n_nodes - 1 : n_nodes;  // bonded: share the left node
    g.node_end = g.node_begin + static_cast<std::size_t>(n) + 1;
    n_cells = g.cell_end;
    n_nodes = g.node_end;
    bodies.push_back(g);
    body_names.push_back(body.name);
  }

  node_X.assign(n_nodes, 0.0);
  node_mass.assign(n_nodes, 0.0);
  node_body.assign(n_nodes, 0);
  left_node.resize(n_cells);
  cell_dX.resize(n_cells);
  cell_rho0.resize(n_cells);
  cell_M.resize(n_cells);
  cell_c.resize(n_cells);
  cell_M_over_dX.resize(n_cells);
  cell_compliance.resize(n_cells);
  cell_body.resize(n_cells);

  // 2. Geometry, material data and lumped masses (m_i = sum of half the adjacent cell masses).
  courant_one_dt_ = std::numeric_limits<double>::infinity();
  for (const BodyGrid& g : bodies) {
    const Body& body = scene.bodies[g.body];
    const Material& mat = scene.material_of(body);
    const double rho0 = mat.density();  // kg/m^3
    const double M = mat.modulus(0.0);  // Pa, K + 4G/3 for linear_elastic
    const double c = mat.wave_speed();  // m/s
    const std::size_t n = g.cells();
    for (std::size_t k = 0; k <= n; ++k) {
      const std::size_t i = g.node_begin + k;
      // The last node is placed at `to` exactly, so touching bodies touch exactly.
      node_X[i] = (k == n) ? body.to : body.from + static_cast<double>(k) * g.dX;
      if (!(bonded && k == 0 && g.body > 0)) node_body[i] = g.body;
    }
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t j = g.cell_begin + k;
      left_node[j] = static_cast<std::uint32_t>(g.node_begin + k);
      cell_dX[j] = g.dX;
      cell_rho0[j] = rho0;
      cell_M[j] = M;
      cell_c[j] = c;
      cell_M_over_dX[j] = M / g.dX;
      cell_compliance[j] = g.dX / M;
      cell_body[j] = g.body;
      const double half_mass = 0.5 * rho0 * g.dX;  // kg/m^2
      node_mass[g.node_begin + k] += half_mass;
      node_mass[g.node_begin + k + 1] += half_mass;
    }
    courant_one_dt_ = std::min(courant_one_dt_, g.dX / c);
  }
  inv_mass.resize(n_nodes);
  for (std::size_t i = 0; i < n_nodes; ++i) inv_mass[i] = 1.0 / node_mass[i];

  // 3. End conditions that hold a velocity.
  if (scene.left.prescribes_velocity()) held.push_back({0, scene.left.prescribed_velocity()});
  if (scene.right.prescribes_velocity()) {
    held.push_back({n_nodes - 1, scene.right.prescribed_velocity()});
  }

  // 4. Separable interfaces: the contact pairs.
  if (!bonded) {
    for (std::size_t b = 1; b < bodies.size(); ++b) {
      ContactPair p;
      p.left_node = bodies[b - 1].node_end - 1;
      p.right_node = bodies[b].node_begin;
      p.left_cell = bodies[b - 1].cell_end - 1;
      p.right_cell = bodies[b].cell_begin;
      p.left_mass = node_mass[p.left_node];
      p.right_mass = node_mass[p.right_node];
      contacts.push_back(p);
    }
  }

  // 5. FCT chains: one per body when separable, one for all when bonded; held nodes left out.
  auto make_chain = [&](std::size_t first_body, std::size_t last_body) {
    FctChain ch;
    ch.node_begin = bodies[first_body].node_begin;
    ch.node_end = bodies[last_body].node_end;
    ch.cell_begin = bodies[first_body].cell_begin;
    ch.cell_end = bodies[last_body].cell_end;
    for (const HeldNode& h : held) {
      if (h.node == ch.node_begin) ++ch.node_begin;
      if (h.node + 1 == ch.node_end) --ch.node_end;
    }
    for (std::size_t j = ch.cell_begin; j < ch.cell_end; ++j) {
      ch.max_c_over_dX = std::max(ch.max_c_over_dX, cell_c[j] / cell_dX[j]);
    }
    chains.push_back(ch);
  };
  if (bonded) {
    make_chain(0, bodies.size() - 1);
  } else {
    for (std::size_t b = 0; b < bodies.size(); ++b) make_chain(b, b);
  }
}

void fill_tolerance_scales(const StaggeredGrid& grid, double velocity_scale,
                           std::span<double> positions, std::span<double> velocities,
                           std::span<double> stresses) {
  const double dx_min = *std::min_element(grid.cell_dX.begin(), grid.cell_dX.end());
  std::fill(positions.begin(), positions.end(), dx_min);
  std::fill(velocities.begin(), velocities.end(), velocity_scale);
  for (std::size_t j = 0; j < stresses.size(); ++j)
    stresses[j] = grid.cell_rho0[j] * grid.cell_c[j] * velocity_scale;  // acoustic: sigma = Z v
}

void fail_length_ratio(const StaggeredGrid& grid, const char* solver, std::size_t j, double ratio,
                       double t) {
  const std::size_t body = static_cast<std::size_t>(grid.cell_body[j]);
  const BodyGrid& g = grid.bodies[body];
  throw NumericalError(fmt::format(
      "{}: cell {} of body '{}' (reference X = {:.6e} .. {:.6e} m) {} at t = {:.6e} s: "
      "J = dx / dX = {:.3e}, below the limit {:g}. The compression (strain J - 1) is beyond what "
      "the linear elastic model represents: the strain is about impact speed / wave speed",
      solver, j - g.cell_begin, grid.body_names[body], grid.node_X[grid.left_node[j]],
      grid.node_X[grid.left_node[j] + 1], ratio > 0 ? "collapsed" : "inverted", t, ratio,
      kMinLengthRatio));
}

}  // namespace fctlab::fd
