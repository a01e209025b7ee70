#include "evbatch/core/skeleton_descriptors.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "evbatch/core/skeletal_geodesics.h"

namespace evbatch {
namespace {

// The off-diagonal values of a symmetric matrix, sorted (each pair counted in both orders, which
// leaves medians and mid-ranks as over the distinct pairs).
std::vector<double> sorted_off_diagonal(const Eigen::MatrixXd& m) {
  std::vector<double> values;
  values.reserve(static_cast<std::size_t>(m.rows() * (m.rows() - 1)));
  for (int i = 0; i < m.rows(); ++i) {
    for (int j = 0; j < m.cols(); ++j) {
      if (i != j) values.push_back(m(i, j));
    }
  }
  std::sort(values.begin(), values.end());
  return values;
}

// The path radii normalised by `scale`, and the model's largest and median path radius. A
// feature's "path" to itself is not a path: only pairs of distinct features set the scales.
Eigen::MatrixXd scale_path_radius(const Eigen::MatrixXd& raw, PathRadiusScale scale, double* max,
                                  double* median) {
  const std::vector<double> values = sorted_off_diagonal(raw);
  const std::size_t n = values.size();
  *max = values.back();
  *median = n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
  switch (scale) {
    case PathRadiusScale::kMax:
      return *max > 0.0 ? Eigen::MatrixXd(raw / *max) : raw;
    case PathRadiusScale::kMedian:
      return *median > 0.0 ? Eigen::MatrixXd(raw / *median) : raw;
    case PathRadiusScale::kRank: {
      Eigen::MatrixXd out = Eigen::MatrixXd::Zero(raw.rows(), raw.cols());
      for (int i = 0; i < raw.rows(); ++i) {
        for (int j = 0; j < raw.cols(); ++j) {
          if (i == j) continue;
          const auto below =
              std::lower_bound(values.begin(), values.end(), raw(i, j)) - values.begin();
          const auto upto =
              std::upper_bound(values.begin(), values.end(), raw(i, j)) - values.begin();
          // Each pair is counted in both orders: (below + upto) / 2 is twice its mid-rank + 1.
          out(i, j) = static_cast<double>(below + upto) / (2.0 * static_cast<double>(n));
        }
      }
      return out;
    }
  }
  throw std::invalid_argument("skeleton descriptors: unknown path_radius_scale");
}

}  // namespace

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
  if (!(out.max_mean_geodesic > 0.0) || !(out.max_feature_geodesic > 0.0)) {
    throw std::invalid_argument("skeleton has zero extent: all feature nodes coincide");
  }
  out.centricity.resize(f);
  for (int i = 0; i < f; ++i) out.centricity[i] = mean_geodesic[i] / out.max_mean_geodesic;
  out.path_length = raw_length / out.max_feature_geodesic;
  out.path_radius = scale_path_radius(raw_radius, options.path_radius_scale, &out.max_path_radius,
                                      &out.median_path_radius);
  return out;
}

}  // namespace evbatch
