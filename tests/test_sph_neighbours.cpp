// SPH building blocks: the 1-D sliding-window neighbour list (sph/neighbours.hpp), ghost
// particle sets (sph/boundaries.hpp) and the contact state machine (sph/contact.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <utility>
#include <vector>

#include "sph/boundaries.hpp"
#include "sph/contact.hpp"
#include "sph/neighbours.hpp"
#include "sph/particles.hpp"

namespace fctlab::sph {
namespace {

std::vector<double> jittered_lattice(std::size_t n, double dx, double jitter, unsigned seed) {
  std::mt19937 gen(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  std::vector<double> x(n);
  for (std::size_t i = 0; i < n; ++i) x[i] = (static_cast<double>(i) + u(gen)) * dx;
  return x;
}

TEST(SphNeighbours, SlidingWindowFindsExactlyThePairsWithinReach) {
  const double dx = 1e-4, reach = 3.4e-4;
  for (unsigned seed : {1u, 2u, 3u}) {
    const auto x = jittered_lattice(300, dx, 0.3, seed);
    NeighbourList list;
    list.init(x.size(), reach, 10);  // capacity too small on purpose: it grows
    list.build(x);
    std::set<std::pair<std::uint32_t, std::uint32_t>> got, want;
    for (const auto& p : list.pairs()) {
      EXPECT_LT(p.i, p.j);
      got.insert({p.i, p.j});
    }
    for (std::uint32_t i = 0; i < x.size(); ++i) {
      for (std::uint32_t j = i + 1; j < x.size(); ++j) {
        if (x[j] - x[i] < reach) want.insert({i, j});
      }
    }
    EXPECT_EQ(got, want) << seed;
    EXPECT_EQ(list.builds(), 1);
  }
}

TEST(SphNeighbours, StaleOnlyWhenAMissingPairEntersTheSupport) {
  const double dx = 1e-4, radius = 2.4e-4, reach = radius + dx;  // skin = dx
  std::vector<double> x(50);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<double>(i) * dx;
  NeighbourList list;
  list.init(x.size(), reach, 1000);
  list.build(x);
  EXPECT_FALSE(list.stale(x, radius));
  // A rigid translation and a uniform 20 % compression change no neighbourhood in the support.
  auto y = x;
  for (auto& v : y) v = 0.01 + 0.8 * v;
  EXPECT_FALSE(list.stale(y, radius));
  // Pairs 4 dx apart were not listed (reach 3.4 dx); compressing the four gaps between
  // particles 18 and 22 to 0.55 dx brings them 2.2 dx < 2.4 dx apart: stale.
  y[0] = 0;
  for (std::size_t i = 1; i < y.size(); ++i) y[i] = y[i - 1] + (i >= 19 && i <= 22 ? 0.55 : 1.0) * dx;
  EXPECT_EQ(NeighbourList::first_disorder(y), y.size());
  EXPECT_TRUE(list.stale(y, radius));
  // 0.65 dx gives 2.6 dx: still outside the support, not stale.
  auto z = y;
  for (std::size_t i = 1; i < z.size(); ++i) z[i] = z[i - 1] + (i >= 19 && i <= 22 ? 0.65 : 1.0) * dx;
  EXPECT_FALSE(list.stale(z, radius));
  list.build(y);
  EXPECT_FALSE(list.stale(y, radius));
  EXPECT_EQ(list.builds(), 2);
}

TEST(SphNeighbours, DisorderIsReported) {
  std::vector<double> x = {0.0, 1.0, 2.0, 3.0};
  EXPECT_EQ(NeighbourList::first_disorder(x), 4u);
  x[2] = 0.5;
  EXPECT_EQ(NeighbourList::first_disorder(x), 1u);
}

BodyParticles body(std::size_t first, std::size_t count, double dx, double h_over_dx) {
  BodyParticles b;
  b.first = first;
  b.count = count;
  b.dx = dx;
  b.h = h_over_dx * dx;
  b.rho0 = 7800;
  b.c = 6565.6;  // steel, m/s
  b.modulus = b.rho0 * b.c * b.c;
  return b;
}

TEST(SphGhosts, FreeSurfaceMirrorsPositionsAndFlipsStress) {
  const double dx = 1e-4;
  const auto b = body(0, 10, dx, 1.2);
  GhostSet g(GhostSet::Side::left, GhostSet::Rule::free_surface, b, 0, -1);
  EXPECT_EQ(g.count(), 4);  // ceil(2.4) + 1
  std::vector<double> x(10), v(10), s(10), rho(10, 7800.0), m(10, 7800.0 * dx);
  for (std::size_t i = 0; i < 10; ++i) {
    x[i] = (static_cast<double>(i) + 0.5) * dx;
    v[i] = 3.0 + static_cast<double>(i);
    s[i] = -1e8 * static_cast<double>(i + 1);
  }
  g.update(0.0, x, v, s, rho, m);
  EXPECT_NEAR(g.surface(), 0.0, 1e-18);
  for (int k = 0; k < g.count(); ++k) {
    const auto kk = static_cast<std::size_t>(k);
    EXPECT_EQ(g.source(k), kk);
    EXPECT_NEAR(g.x[kk], -x[kk], 1e-18);
    EXPECT_NEAR(g.depth[kk], x[kk], 1e-18);
    EXPECT_EQ(g.v[kk], v[kk]);       // even
    EXPECT_EQ(g.sigma[kk], -s[kk]);  // odd
    EXPECT_EQ(g.mass[kk], m[kk]);
  }
  // A right face mirrors from the last particle inwards.
  GhostSet r(GhostSet::Side::right, GhostSet::Rule::free_surface, b, 0, -1);
  r.update(0.0, x, v, s, rho, m);
  EXPECT_EQ(r.source(0), 9u);
  EXPECT_NEAR(r.surface(), 10 * dx, 1e-18);
  EXPECT_NEAR(r.x[1], 2 * 10 * dx - x[8], 1e-18);
  EXPECT_EQ(r.sign(), -1.0);
  // Wide kernels in a short body: at most n_b mirrors.
  GhostSet wide(GhostSet::Side::left, GhostSet::Rule::free_surface, body(0, 4, dx, 3.0), 0, -1);
  EXPECT_EQ(wide.count(), 4);
}

TEST(SphGhosts, PrescribedVelocityWallMovesAndMirrorsVelocity) {
  const double dx = 1e-4;
  const auto b = body(0, 8, dx, 1.0);
  GhostSet g(GhostSet::Side::left, GhostSet::Rule::prescribed_velocity, b, 0, -1, 0.0, 5.0);
  EXPECT_EQ(g.count(), 3);
  std::vector<double> x(8), v(8, 1.0), s(8, -2e7), rho(8, 7800.0), m(8, 7800.0 * dx);
  for (std::size_t i = 0; i < 8; ++i) x[i] = (static_cast<double>(i) + 0.5) * dx;
  g.update(2e-6, x, v, s, rho, m);
  EXPECT_NEAR(g.surface(), 1e-5, 1e-18);  // X_wall + V t
  EXPECT_EQ(g.v[0], 2 * 5.0 - 1.0);       // odd about the wall velocity
  EXPECT_EQ(g.sigma[0], -2e7);            // even
  EXPECT_NEAR(g.x[0], 2e-5 - x[0], 1e-18);
}

Particles two_bodies(double gap) {
  Particles p;
  const double dx = 1e-4;
  p.bodies = {body(0, 5, dx, 1.2), body(5, 5, dx, 1.2)};
  for (int i = 0; i < 10; ++i) {
    p.X.push_back((i + 0.5) * dx + (i >= 5 ? gap : 0.0));
    p.mass.push_back(7800 * dx);
    p.rho0.push_back(7800);
    p.body.push_back(i < 5 ? 0 : 1);
  }
  return p;
}

TEST(SphContact, OpensInTensionClosesWhenFacesMeet) {
  auto p = two_bodies(0.0);
  std::vector<double> x = p.X, v(10, 0.0), s(10, 0.0), rho(10, 7800.0);
  Contact c;
  c.init(p, x, rho);
  EXPECT_TRUE(c.closed(0));  // touching
  s[4] = -1e6;
  s[5] = -2e6;
  EXPECT_FALSE(c.update(p, x, v, s, rho));  // compression: stays closed
  s[4] = 3e6;  // mean (3e6 - 2e6) / 2 > 0: tension opens it
  EXPECT_TRUE(c.update(p, x, v, s, rho));
  EXPECT_FALSE(c.closed(0));
  EXPECT_EQ(c.interfaces()[0].openings, 1);
  // Open and overlapping but separating: stays open.
  x[5] -= 1e-6;
  v[4] = -1.0;
  EXPECT_LT(Contact::gap(p, 0, x, rho), 0.0);
  EXPECT_FALSE(c.update(p, x, v, s, rho));
  // Approaching and touching: closes.
  v[4] = 1.0;
  EXPECT_TRUE(c.update(p, x, v, s, rho));
  EXPECT_TRUE(c.closed(0));
  EXPECT_EQ(c.interfaces()[0].closings, 1);
  // At a stiffness jump each face's stress is weighted by the other side's impedance (the
  // acoustic interface stress): a stiff side's tension that the soft side's compression
  // outweighs keeps it closed, where the plain mean opened it.
  p.bodies[1].rho0 = 19300;
  p.bodies[1].c = 5000;  // Z_b = 9.65e7 Pa s/m against Z_a = 5.12e7
  s[4] = -1e6;
  s[5] = 1.5e6;  // mean +0.25e6; (Z_b s_a + Z_a s_b) / (Z_a + Z_b) = -0.16e6
  EXPECT_FALSE(c.update(p, x, v, s, rho));
  EXPECT_TRUE(c.closed(0));
  s[5] = 2.5e6;  // (-9.65e13 + 1.28e14) / 1.48e8 = +0.21e6: tension
  EXPECT_TRUE(c.update(p, x, v, s, rho));
  EXPECT_FALSE(c.closed(0));
}

TEST(SphContact, BodiesApartStartOpen) {
  auto p = two_bodies(2e-5);
  std::vector<double> rho(10, 7800.0);
  Contact c;
  c.init(p, p.X, rho);
  EXPECT_FALSE(c.closed(0));
  EXPECT_NEAR(Contact::gap(p, 0, p.X, rho), 2e-5, 1e-15);
}

}  // namespace
}  // namespace fctlab::sph
