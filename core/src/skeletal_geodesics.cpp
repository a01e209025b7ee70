#include "evbatch/core/skeletal_geodesics.h"

#include <functional>
#include <limits>
#include <queue>

namespace evbatch {

ShortestPathTree shortest_path_tree(
    const std::vector<std::vector<std::pair<int, double>>>& adjacency, int source) {
  const int n = static_cast<int>(adjacency.size());
  ShortestPathTree tree;
  tree.distance.assign(n, std::numeric_limits<double>::infinity());
  tree.predecessor.assign(n, -1);
  tree.settle_order.reserve(n);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> queue;
  std::vector<char> settled(n, 0);
  tree.distance[source] = 0.0;
  queue.emplace(0.0, source);
  while (!queue.empty()) {
    const auto [d, v] = queue.top();
    queue.pop();
    if (settled[v]) continue;
    settled[v] = 1;
    tree.settle_order.push_back(v);
    for (const auto& [w, length] : adjacency[v]) {
      const double candidate = d + length;
      if (candidate < tree.distance[w]) {
        tree.distance[w] = candidate;
        tree.predecessor[w] = v;
        queue.emplace(candidate, w);
      }
    }
  }
  return tree;
}

Eigen::MatrixXd all_pairs_skeletal_geodesics(const SkeletonGraph& graph) {
  const auto adjacency = graph.weighted_adjacency();
  const int n = graph.node_count();
  Eigen::MatrixXd geodesic(n, n);
  for (int s = 0; s < n; ++s) {
    const ShortestPathTree tree = shortest_path_tree(adjacency, s);
    for (int t = 0; t < n; ++t) geodesic(s, t) = tree.distance[t];
  }
  // Symmetrise exactly: floating-point sums along the same path in two directions can differ
  // in the last bit, and the embedding and tests expect geo(a, b) == geo(b, a).
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      const double d = std::min(geodesic(a, b), geodesic(b, a));
      geodesic(a, b) = geodesic(b, a) = d;
    }
  }
  return geodesic;
}

}  // namespace evbatch
