#pragma once
// Neighbour search in 1-D (DESIGN.md: sph/ "neighbour search"), cells-free: the particles stay
// sorted by position (a 1-D Lagrangian particle set does not reorder; `first_disorder` checks
// it), so the neighbours of i are a contiguous window of the sorted order and one sliding
// window finds every pair in O(N + pairs). The list is a Verlet list: it holds all pairs closer
// than reach = support radius + skin at build time, and stays valid as long as no particle
// outside a window has come within the support radius. That is checked exactly and cheaply
// (`stale`, O(N)): for each i only the first particle past its window, because positions are
// sorted. Positions change little (small strains), so rebuilds are rare.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace fctlab::sph {

/// A neighbour pair i < j (sorted order, so x_i < x_j).
struct NeighbourPair {
  std::uint32_t i = 0, j = 0;
};

class NeighbourList {
 public:
  /// n particles; reach (m): window radius of the build (support radius + skin);
  /// capacity: pairs to reserve (the list only allocates when it outgrows it).
  void init(std::size_t n, double reach, std::size_t capacity);
  /// Every pair i < j with x_j - x_i < reach: a sliding window over the sorted order.
  void build(std::span<const double> x);
  /// True when a pair missing from the list has come closer than `radius` (m), the largest
  /// kernel support radius, so that the list must be rebuilt. Assumes sorted x.
  bool stale(std::span<const double> x, double radius) const;
  /// Index i of the first i with x[i+1] <= x[i] (the order broke), or size() if sorted.
  static std::size_t first_disorder(std::span<const double> x);

  std::span<const NeighbourPair> pairs() const { return pairs_; }
  double reach() const { return reach_; }
  /// end[i]: the first j > i outside i's window at the last build (the particle `stale`
  /// tests for i), for callers that fuse the test into a pass of their own.
  std::span<const std::uint32_t> window_ends() const { return end_; }
  long builds() const { return builds_; }

 private:
  std::vector<NeighbourPair> pairs_;
  std::vector<std::uint32_t> end_;  ///< first j > i outside i's window at the last build
  double reach_ = 0;
  long builds_ = 0;
};

}  // namespace fctlab::sph
