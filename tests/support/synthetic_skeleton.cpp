#include "synthetic_skeleton.h"

#include <cmath>
#include <random>
#include <string>

namespace evbatch::testing {
namespace {

// Appends a chain from node `from` to `to_point` with nodes every 1/density; returns last node.
int add_chain(SkeletonGraph& g, int from, const Eigen::Vector3d& to_point, double end_radius,
              double density) {
  const Eigen::Vector3d start = g.nodes[from].position;
  const double start_radius = g.nodes[from].radius;
  const int steps = std::max(2, static_cast<int>(std::ceil((to_point - start).norm() * density)));
  int previous = from;
  for (int s = 1; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    g.nodes.push_back({start + t * (to_point - start), start_radius + t * (end_radius - start_radius)});
    const int id = g.node_count() - 1;
    g.edges.emplace_back(previous, id);
    previous = id;
  }
  return previous;
}

int add_node(SkeletonGraph& g, const Eigen::Vector3d& p, double r) {
  g.nodes.push_back({p, r});
  return g.node_count() - 1;
}

}  // namespace

SkeletonGraph make_person(const PersonShape& s, std::vector<std::string>* names) {
  SkeletonGraph g;
  const double density = s.samples_per_unit;
  const int pelvis = add_node(g, {0, 0, 0}, 0.12);
  const int neck = add_chain(g, pelvis, {0, 0, 0.5}, 0.1, density);
  auto leg = [&](double side) {
    const Eigen::Vector3d hip(0, side * s.hip_width, -0.05);
    const int top = add_chain(g, pelvis, hip, 0.08, density);
    const Eigen::Vector3d ankle =
        hip + s.leg_length * Eigen::Vector3d(0, side * std::sin(s.leg_spread), -std::cos(s.leg_spread));
    const int heel = add_chain(g, top, ankle, 0.04, density);
    const Eigen::Vector3d toe =
        ankle + s.foot_length * Eigen::Vector3d(std::cos(s.foot_turn), side * std::sin(s.foot_turn), -0.2);
    return add_chain(g, heel, toe, 0.02, density);
  };
  auto arm = [&](double side) {
    const Eigen::Vector3d shoulder(0, side * 0.2, 0.48);
    const int top = add_chain(g, neck, shoulder, 0.05, density);
    return add_chain(g, top, shoulder + Eigen::Vector3d(0, side * 0.05, -s.arm_length), 0.03, density);
  };
  const int left_foot = leg(1.0);
  const int right_foot = leg(-1.0);
  const int left_hand = arm(1.0);
  const int right_hand = arm(-1.0);
  const int head = add_chain(g, neck, {0, 0, 0.75}, 0.08, density);
  if (names != nullptr) {
    names->assign(g.node_count(), "");
    (*names)[pelvis] = "pelvis_junction";
    (*names)[neck] = "neck_junction";
    (*names)[left_foot] = "left_foot";
    (*names)[right_foot] = "right_foot";
    (*names)[left_hand] = "left_hand";
    (*names)[right_hand] = "right_hand";
    (*names)[head] = "head_top";
  }
  return g;
}

SkeletonGraph make_quadruped(const QuadrupedShape& s, std::vector<std::string>* names) {
  SkeletonGraph g;
  const double density = s.samples_per_unit;
  const double half = 0.5 * s.body_length;
  const int hips = add_node(g, {-half, 0, 0}, s.body_radius);
  const int shoulders = add_chain(g, hips, {half, 0, 0}, s.body_radius * 1.1, density);
  const double width = 0.12;
  auto leg = [&](int root, double x, double y, double swing) {
    const Eigen::Vector3d hip_point(x, y, -0.05);
    const int top = add_chain(g, root, hip_point, s.limb_radius * 1.5, density);
    const Eigen::Vector3d foot =
        hip_point + s.leg_length * Eigen::Vector3d(std::sin(swing), 0.0, -std::cos(swing));
    return add_chain(g, top, foot, s.limb_radius, density);
  };
  const int left_fore = leg(shoulders, half, width, s.fore_leg_swing);
  const int right_fore = leg(shoulders, half, -width, s.fore_leg_swing);
  const int left_hind = leg(hips, -half, width, s.hind_leg_swing);
  const int right_hind = leg(hips, -half, -width, s.hind_leg_swing);
  const Eigen::Vector3d tail_tip =
      Eigen::Vector3d(-half, 0, 0) +
      s.tail_length * Eigen::Vector3d(-std::cos(s.tail_lift), 0.0, std::sin(s.tail_lift));
  const int tail = add_chain(g, hips, tail_tip, s.limb_radius * 0.5, density);
  const Eigen::Vector3d head_point =
      Eigen::Vector3d(half, 0, 0) +
      s.neck_length * Eigen::Vector3d(std::cos(s.neck_lift), 0.0, std::sin(s.neck_lift));
  const int head = add_chain(g, shoulders, head_point, s.body_radius * 0.7, density);
  const int nose =
      add_chain(g, head, head_point + Eigen::Vector3d(s.head_length, 0, -0.03), s.limb_radius, density);
  int left_ear = -1, right_ear = -1;
  if (s.with_ears) {
    left_ear = add_chain(g, head, head_point + Eigen::Vector3d(-0.03, 0.07, s.ear_length),
                         s.limb_radius * 0.4, density);
    right_ear = add_chain(g, head, head_point + Eigen::Vector3d(-0.03, -0.07, s.ear_length),
                          s.limb_radius * 0.4, density);
  }
  if (names != nullptr) {
    names->assign(g.node_count(), "");
    (*names)[left_fore] = "left_fore_foot";
    (*names)[right_fore] = "right_fore_foot";
    (*names)[left_hind] = "left_hind_foot";
    (*names)[right_hind] = "right_hind_foot";
    (*names)[tail] = "tail_tip";
    (*names)[nose] = "nose";
    (*names)[hips] = "back_junction";
    (*names)[shoulders] = "front_junction";
    if (s.with_ears) {
      (*names)[left_ear] = "left_ear";
      (*names)[right_ear] = "right_ear";
      (*names)[head] = "head_junction";
    }
  }
  return g;
}

SkeletonGraph make_random_tree(int junctions, std::uint32_t seed, int extra_degree4,
                               double samples_per_unit) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_real_distribution<double> length(0.3, 1.0);
  std::uniform_real_distribution<double> radius(0.02, 0.12);
  SkeletonGraph g;
  g.nodes.push_back({Eigen::Vector3d::Zero(), 0.1});
  int tip = add_chain(g, 0, Eigen::Vector3d(length(rng), 0, 0), radius(rng), samples_per_unit);
  (void)tip;
  // Grow: attach a new branch at a random degree-2 node (making a junction), or at a junction
  // of degree 3 (making it degree 4) while extra_degree4 remain.
  int made_junctions = 0, made_degree4 = 0;
  while (made_junctions < junctions || made_degree4 < extra_degree4) {
    const std::vector<int> degree = g.degrees();
    std::vector<int> choices;
    const bool want_degree4 = made_junctions >= junctions;
    for (int v = 0; v < g.node_count(); ++v) {
      if (want_degree4 ? degree[v] == 3 : degree[v] == 2) choices.push_back(v);
    }
    if (choices.empty()) break;
    const int at = choices[std::uniform_int_distribution<int>(0, choices.size() - 1)(rng)];
    Eigen::Vector3d direction(unit(rng), unit(rng), unit(rng));
    if (direction.norm() < 1e-3) direction = Eigen::Vector3d::UnitZ();
    direction.normalize();
    add_chain(g, at, g.nodes[at].position + length(rng) * direction, radius(rng), samples_per_unit);
    if (want_degree4) {
      ++made_degree4;
    } else {
      ++made_junctions;
    }
  }
  return g;
}

SkeletonGraph transformed(const SkeletonGraph& graph, const Eigen::Matrix3d& rotation, double scale,
                          const Eigen::Vector3d& translation) {
  SkeletonGraph out = graph;
  for (auto& node : out.nodes) {
    node.position = scale * (rotation * node.position) + translation;
    node.radius *= scale;
  }
  return out;
}

SkeletonGraph mirrored(const SkeletonGraph& graph) {
  SkeletonGraph out = graph;
  for (auto& node : out.nodes) node.position.y() = -node.position.y();
  return out;
}

}  // namespace evbatch::testing
