#pragma once
// Skeletal geodesics: shortest-path distances along skeleton edges (paper §4.2, geo(., .)).

#include <Eigen/Core>
#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

struct ShortestPathTree {
  std::vector<double> distance;  // model units; +inf where unreachable
  std::vector<int> predecessor;  // -1 at the source and where unreachable
  std::vector<int> settle_order; // nodes in the order Dijkstra settled them (source first)
};

// Dijkstra from one node. Ties are broken by node index, so the tree is deterministic.
[[nodiscard]] ShortestPathTree shortest_path_tree(
    const std::vector<std::vector<std::pair<int, double>>>& adjacency, int source);

// All-pairs skeletal geodesics (node_count x node_count), symmetric, model units.
[[nodiscard]] Eigen::MatrixXd all_pairs_skeletal_geodesics(const SkeletonGraph& graph);

}  // namespace evbatch
