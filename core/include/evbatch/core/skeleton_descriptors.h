#pragma once
// Per-model descriptors of the feature nodes (paper §4.2): skeletal geodesics, centricity,
// path length and average path radius. Precomputed once per model before any search.

#include <Eigen/Core>
#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

struct SkeletonDescriptorOptions {
  // How the average radius along a skeletal path is taken: true weights each edge's mean end
  // radius by its length (a path's integral of radius / its length); false averages the radii of
  // the path's nodes uniformly. Model units either way; normalised afterwards to [0, 1].
  bool length_weighted_path_radius = true;
};

struct SkeletonDescriptors {
  FeatureNodes features;
  // Skeletal geodesic from every feature node to every skeletal node (features x nodes), in model
  // units: Dijkstra over the skeleton's edges (§4.2, geo(p, p_i)).
  Eigen::MatrixXd feature_to_node_geodesic;
  // Normalised centricity c_p in [0, 1] per feature: mean geodesic to all skeletal nodes
  // (feature and non-feature, footnote ‡) divided by the model's maximum over feature nodes (T1).
  std::vector<double> centricity;
  // Pairwise geodesic between feature nodes divided by the model's maximum: [0, 1] (T2, eq. 1).
  Eigen::MatrixXd path_length;
  // Pairwise average radius along the shortest path divided by the model's maximum (T2, eq. 2).
  Eigen::MatrixXd path_radius;
  // Raw (model-unit) maxima used for the normalisations above, for diagnostics.
  double max_feature_geodesic = 0.0;
  double max_path_radius = 0.0;
  double max_mean_geodesic = 0.0;
};

// Preconditions (std::invalid_argument): a valid, connected graph with at least two feature nodes.
[[nodiscard]] SkeletonDescriptors compute_skeleton_descriptors(
    const SkeletonGraph& graph, const SkeletonDescriptorOptions& options = {});

}  // namespace evbatch
