#pragma once
// Small hand-checkable graphs shared by the core tests.
#include <algorithm>
#include <string>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/skeleton_graph.h"

namespace evbatch::testing {

// A "Y": centre node 0 at the origin joined to three arms of lengths 1, 2, 3 along x, y, z,
// each a single edge. Radii: centre 1, arm tips 0.5, 0.25, 0.125.
inline SkeletonGraph make_y_graph() {
  SkeletonGraph g;
  g.nodes = {{Eigen::Vector3d(0, 0, 0), 1.0},
             {Eigen::Vector3d(1, 0, 0), 0.5},
             {Eigen::Vector3d(0, 2, 0), 0.25},
             {Eigen::Vector3d(0, 0, 3), 0.125}};
  g.edges = {{0, 1}, {0, 2}, {0, 3}};
  return g;
}

// A feature graph with a name per feature (the synthetic skeleton's node names).
struct NamedFeatureGraph {
  FeatureGraph graph;
  std::vector<std::string> names;  // by feature index
  [[nodiscard]] int index(const std::string& name) const {
    return static_cast<int>(std::find(names.begin(), names.end(), name) - names.begin());
  }
};

inline NamedFeatureGraph named_feature_graph(const SkeletonGraph& skeleton,
                                             const std::vector<std::string>& node_names) {
  NamedFeatureGraph out;
  out.graph = build_feature_graph(skeleton, {}).graph;
  for (const int skeletal : out.graph.skeletal_index) out.names.push_back(node_names[skeletal]);
  return out;
}

}  // namespace evbatch::testing
