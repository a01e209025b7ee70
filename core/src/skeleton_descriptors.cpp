#include "evbatch/core/skeleton_descriptors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "evbatch/core/skeletal_geodesics.h"

namespace evbatch {

SkeletonDescriptors compute_skeleton_descriptors(const SkeletonGraph& graph,
                                                 const SkeletonDescriptorOptions& options) {
  graph.validate();
  int components = 0;
  (void)connected_components(graph, &components);  // only the count matters here
  if (components != 1) {
    throw std::invalid_argument("skeleton has " + std::to_string(components) +
                                " connected components; descriptors need one");
  }
  SkeletonDescriptors out;
  out.features = find_feature_nodes(graph);
  const int f = out.features.size();
  if (f < 2) {
    throw std::invalid_argument("skeleton has " + std::to_string(f) +
                                " feature nodes; at least two are needed");
  }
  const int n = graph.node_count();
  const auto adjacency = graph.weighted_adjacency();
  out.feature_to_node_geodesic.resize(f, n);
  Eigen::MatrixXd raw_length(f, f);
  Eigen::MatrixXd raw_radius(f, f);
  std::vector<double> mean_geodesic(f, 0.0);
  for (int i = 0; i < f; ++i) {
    const int source = out.features.skeletal_index[i];
    const ShortestPathTree tree = shortest_path_tree(adjacency, source);
    // Accumulate radius along each tree path in settle order (a node's predecessor settles first).
    std::vector<double> radius_integral(n, 0.0);  // integral of radius over path length
    std::vector<double> radius_sum(n, 0.0);       // sum of node radii along the path
    std::vector<int> path_nodes(n, 0);
    for (int v : tree.settle_order) {
      const int u = tree.predecessor[v];
      if (u < 0) {
        radius_sum[v] = graph.nodes[v].radius;
        path_nodes[v] = 1;
        continue;
      }
      const double length = tree.distance[v] - tree.distance[u];
      radius_integral[v] =
          radius_integral[u] + length * 0.5 * (graph.nodes[u].radius + graph.nodes[v].radius);
      radius_sum[v] = radius_sum[u] + graph.nodes[v].radius;
      path_nodes[v] = path_nodes[u] + 1;
    }
    double sum = 0.0;
    for (int v = 0; v < n; ++v) {
      out.feature_to_node_geodesic(i, v) = tree.distance[v];
      sum += tree.distance[v];
    }
    mean_geodesic[i] = sum / n;
    for (int j = 0; j < f; ++j) {
      const int target = out.features.skeletal_index[j];
      raw_length(i, j) = tree.distance[target];
      const bool use_integral = options.length_weighted_path_radius && tree.distance[target] > 0.0;
      raw_radius(i, j) = use_integral ? radius_integral[target] / tree.distance[target]
                                      : radius_sum[target] / path_nodes[target];
    }
  }
  // Symmetrise: both directions walk the same path, but sums can differ in the last bit.
  for (int i = 0; i < f; ++i) {
    for (int j = i + 1; j < f; ++j) {
      const double length = std::min(raw_length(i, j), raw_length(j, i));
      raw_length(i, j) = raw_length(j, i) = length;
      const double radius = 0.5 * (raw_radius(i, j) + raw_radius(j, i));
      raw_radius(i, j) = raw_radius(j, i) = radius;
    }
  }
  out.max_mean_geodesic = *std::max_element(mean_geodesic.begin(), mean_geodesic.end());
  out.max_feature_geodesic = raw_length.maxCoeff();
  // A feature's "path" to itself is not a path: only pairs of distinct features set the scale.
  out.max_path_radius = 0.0;
  for (int i = 0; i < f; ++i) {
    for (int j = 0; j < f; ++j) {
      if (i != j) out.max_path_radius = std::max(out.max_path_radius, raw_radius(i, j));
    }
  }
  if (!(out.max_mean_geodesic > 0.0) || !(out.max_feature_geodesic > 0.0)) {
    throw std::invalid_argument("skeleton has zero extent: all feature nodes coincide");
  }
  out.centricity.resize(f);
  for (int i = 0; i < f; ++i) out.centricity[i] = mean_geodesic[i] / out.max_mean_geodesic;
  out.path_length = raw_length / out.max_feature_geodesic;
  out.path_radius =
      out.max_path_radius > 0.0 ? Eigen::MatrixXd(raw_radius / out.max_path_radius) : raw_radius;
  return out;
}

}  // namespace evbatch
