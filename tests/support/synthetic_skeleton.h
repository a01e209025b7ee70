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

struct PersonShape {
  double leg_length = 0.85;
  double foot_length = 0.12;   // the foot leaves the ankle forwards (+x)
  double hip_width = 0.1;      // hip joints at +-hip_width beside the pelvis junction
  double arm_length = 0.5;
  double samples_per_unit = 50.0;
  double leg_spread = 0.0;     // radians: both legs swung outwards
  double foot_turn = 0.0;      // radians: both feet turned outwards about the vertical
};

// A standing person facing +x, up +z, left side +y: junctions at the pelvis and the neck, and
// terminals at the toes, the hands (arms hanging at the sides) and the head. Its feature nodes
// lie close to the plane x = 0 but for the feet. Names as in make_quadruped.
SkeletonGraph make_person(const PersonShape& shape, std::vector<std::string>* names = nullptr);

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
