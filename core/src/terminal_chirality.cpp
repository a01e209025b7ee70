#include "evbatch/core/terminal_chirality.h"

#include <Eigen/Geometry>
#include <stdexcept>

namespace evbatch {
namespace {

Eigen::Vector3d unit_or_zero(const Eigen::Vector3d& v) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : Eigen::Vector3d::Zero();
}

}  // namespace

void TerminalChiralityOptions::validate() const {
  if (!(tip_fraction > 0.0 && tip_fraction <= 1.0)) {
    throw std::invalid_argument("terminal_chirality: tip_fraction must be in (0, 1]");
  }
  if (!(root_fraction > 0.0 && root_fraction <= 1.0)) {
    throw std::invalid_argument("terminal_chirality: root_fraction must be in (0, 1]");
  }
}

std::vector<double> terminal_chirality(const SkeletonGraph& skeleton, const FeatureNodes& features,
                                       const TerminalChiralityOptions& options,
                                       Eigen::Matrix3Xd* leaving) {
  options.validate();
  const int n = skeleton.node_count();
  if (leaving != nullptr) leaving->setZero(3, features.size());
  const std::vector<std::vector<std::pair<int, double>>> adjacency = skeleton.weighted_adjacency();
  std::vector<double> result(features.size(), 0.0);
  std::vector<int> path;
  std::vector<double> length;  // skeletal length from the tip to path[i]
  for (int f = 0; f < features.size(); ++f) {
    if (features.kind[f] != FeatureKind::kTerminal) continue;
    const int tip = features.skeletal_index[f];
    if (tip < 0 || tip >= n) {
      throw std::invalid_argument("terminal_chirality: feature node index out of range");
    }
    // Walk the chain of degree-2 nodes from the tip to the first node of another degree.
    path.assign(1, tip);
    length.assign(1, 0.0);
    int previous = -1;
    while (static_cast<int>(path.size()) <= n) {
      const int at = path.back();
      const auto& edges = adjacency[at];
      if (at != tip && edges.size() != 2) break;
      int next = -1;
      double step = 0.0;
      for (const auto& [to, w] : edges) {
        if (to != previous && to != at) {
          next = to;
          step = w;
          break;
        }
      }
      if (next < 0) break;
      previous = at;
      path.push_back(next);
      length.push_back(length.back() + step);
    }
    const int root = path.back();
    if (adjacency[root].size() < 3 || length.back() <= 0.0) continue;  // no junction ends it
    const double total = length.back();
    std::size_t k_tip = 0, k_root = 0;
    while (k_tip + 1 < path.size() && length[k_tip] < options.tip_fraction * total) ++k_tip;
    while (k_root + 1 < path.size() && length[k_root] < total - options.root_fraction * total) {
      ++k_root;
    }
    const Eigen::Vector3d& x_tip = skeleton.nodes[tip].position;
    const Eigen::Vector3d& x_root = skeleton.nodes[root].position;
    const Eigen::Vector3d t = unit_or_zero(skeleton.nodes[path[k_tip]].position - x_tip);
    const Eigen::Vector3d l = unit_or_zero(x_root - x_tip);
    const Eigen::Vector3d b = unit_or_zero(skeleton.nodes[path[k_root]].position - x_root);
    result[f] = t.dot(l.cross(b));
    if (leaving != nullptr) leaving->col(f) = b;
  }
  return result;
}

}  // namespace evbatch
