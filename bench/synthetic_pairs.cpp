#include "synthetic_pairs.h"

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

#include "synthetic_skeleton.h"

namespace evbatch::bench {
namespace {

FeatureGraph features_of(const SkeletonGraph& skeleton, int expected, const char* what) {
  FeatureGraph graph = build_feature_graph(skeleton).graph;
  if (graph.size() != expected) {
    throw std::runtime_error(std::string("bench/synthetic_pairs.cpp: ") + what + " has " +
                             std::to_string(graph.size()) + " features, expected " +
                             std::to_string(expected));
  }
  return graph;
}

SkeletonGraph jittered(const SkeletonGraph& graph, double sigma, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  SkeletonGraph out = graph;
  for (auto& node : out.nodes) node.position += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
  return out;
}

// Appends a straight chain of `steps` nodes from node `from` towards `tip`.
void add_twig(SkeletonGraph& g, int from, const Eigen::Vector3d& tip, double radius, int steps) {
  const Eigen::Vector3d start = g.nodes[from].position;
  int previous = from;
  for (int s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    g.nodes.push_back({start + t * (tip - start), radius});
    g.edges.emplace_back(previous, g.node_count() - 1);
    previous = g.node_count() - 1;
  }
}

}  // namespace

FeatureGraphPair make_tree_pair(int features, std::uint32_t seed) {
  if (features < 4) throw std::invalid_argument("bench/synthetic_pairs.cpp: features must be >= 4");
  const int degree4 = features % 2;
  const int junctions = (features - 2 - degree4) / 2;
  const SkeletonGraph p = testing::make_random_tree(junctions, seed, degree4);
  const Eigen::Matrix3d rotation =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const SkeletonGraph q = jittered(
      testing::transformed(p, rotation, 1.3, Eigen::Vector3d(0.5, -0.2, 2.0)), 0.004, seed + 1000);
  const std::string size = std::to_string(features) + "x" + std::to_string(features);
  return {"tree/" + size, features_of(p, features, "tree P"), features_of(q, features, "tree Q")};
}

FeatureGraphPair make_unrelated_tree_pair(int p_features, int q_features, std::uint32_t seed) {
  auto tree = [](int features, std::uint32_t s) {
    const int degree4 = features % 2;
    return testing::make_random_tree((features - 2 - degree4) / 2, s, degree4);
  };
  return {"tree_unrelated/" + std::to_string(p_features) + "x" + std::to_string(q_features),
          features_of(tree(p_features, seed), p_features, "unrelated tree P"),
          features_of(tree(q_features, seed + 1), q_features, "unrelated tree Q")};
}

SkeletonGraph make_twiggy_quadruped(int features, bool second_pose, std::uint32_t seed) {
  if (features < 11) {
    throw std::invalid_argument("bench/synthetic_pairs.cpp: a quadruped has at least 11 features");
  }
  testing::QuadrupedShape shape;
  if (second_pose) {  // a heavier, elephant-like animal in a walking pose
    shape.body_length = 1.2;
    shape.leg_length = 0.7;
    shape.body_radius = 0.2;
    shape.limb_radius = 0.07;
    shape.fore_leg_swing = 0.3;
    shape.hind_leg_swing = -0.25;
    shape.tail_lift = -0.5;
    shape.neck_lift = 0.2;
  }
  SkeletonGraph g = testing::make_quadruped(shape);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> length(0.04, 0.12);
  int missing = features - 11;
  // Odd gap: one twig at an existing junction (adds only a terminal); the rest at degree-2
  // nodes away from features, each adding a junction and a terminal.
  bool at_junction = missing % 2 == 1;
  while (missing > 0) {
    const std::vector<int> degree = g.degrees();
    std::vector<int> choices;
    for (int v = 0; v < g.node_count(); ++v) {
      if (at_junction ? degree[v] >= 3 : degree[v] == 2) choices.push_back(v);
    }
    const int at = choices[std::uniform_int_distribution<int>(0, choices.size() - 1)(rng)];
    Eigen::Vector3d direction(unit(rng), unit(rng), unit(rng));
    if (direction.norm() < 1e-3) direction = Eigen::Vector3d::UnitZ();
    direction.normalize();
    const Eigen::Vector3d tip = g.nodes[at].position + length(rng) * direction;
    add_twig(g, at, tip, 0.3 * g.nodes[at].radius, 4);
    missing -= at_junction ? 1 : 2;
    at_junction = false;
  }
  return g;
}

FeatureGraphPair make_quadruped_pair(int p_features, int q_features, std::uint32_t seed) {
  return {
      "quadruped/" + std::to_string(p_features) + "x" + std::to_string(q_features),
      features_of(make_twiggy_quadruped(p_features, false, seed), p_features, "quadruped P"),
      features_of(make_twiggy_quadruped(q_features, true, seed + 1), q_features, "quadruped Q")};
}

}  // namespace evbatch::bench
