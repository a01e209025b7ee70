#pragma once
// Synthetic skeletons with known structure, for tests and benchmarks.

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch::testing {

struct QuadrupedShape {
  double body_length = 1.0;
  double leg_length = 0.55;
  double neck_length = 0.35;
  double head_length = 0.22;
  double tail_length = 0.45;
  double ear_length = 0.10;
  double body_radius = 0.12;
  double limb_radius = 0.04;
  double samples_per_unit = 40.0;  // skeletal node density along bones
  // Bend angles (radians) at the hips and shoulders, to make a different pose.
  double fore_leg_swing = 0.0;
  double hind_leg_swing = 0.0;
  double tail_lift = 0.0;
  double neck_lift = 0.6;
  bool with_ears = true;
};

// A dog-like skeleton facing +x, up +z, left side +y: 3 junctions (head, shoulders, hips) and 8
// terminals (nose, left ear, right ear, tail tip, 4 feet). Terminal names in `names` by
// skeletal node index (empty for non-terminals).
SkeletonGraph make_quadruped(const QuadrupedShape& shape, std::vector<std::string>* names = nullptr);

// A random tree skeleton with exactly `junctions` degree-3 junctions and junctions + 2
// terminals (plus `extra_degree4` junctions of degree 4 when asked), deterministic per seed.
SkeletonGraph make_random_tree(int junctions, std::uint32_t seed, int extra_degree4 = 0,
                               double samples_per_unit = 20.0);

// Applies x -> scale * R x + t to every node position and scales radii.
SkeletonGraph transformed(const SkeletonGraph& graph, const Eigen::Matrix3d& rotation,
                          double scale, const Eigen::Vector3d& translation);

// Mirror image through the plane y = 0 (swaps left and right).
SkeletonGraph mirrored(const SkeletonGraph& graph);

}  // namespace evbatch::testing
