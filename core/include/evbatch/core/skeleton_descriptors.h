#pragma once
// Per-model descriptors of the feature nodes (paper §4.2): skeletal geodesics, centricity,
// path length and average path radius. Precomputed once per model before any search.

#include <Eigen/Core>
#include <vector>

#include "evbatch/core/skeleton_graph.h"

namespace evbatch {

// How a model's path radii are put on a common scale before T2 compares two models' values.
enum class PathRadiusScale {
  kMax,     // divided by the model's largest path radius: [0, 1] (the paper, eq. 2)
  kMedian,  // divided by the median over pairs of distinct features: one thick part (a body
            // as thick as the limbs, a trunk) moves the scale less than it moves the maximum
  kRank,    // the value's mid-rank among the model's pairs of distinct features,
            // (rank + 0.5) / pairs in (0, 1): unchanged by any increasing map of the radii
};

struct SkeletonDescriptorOptions {
  // How the average radius along a skeletal path is taken: true weights each edge's mean end
  // radius by its length (a path's integral of radius / its length); false averages the radii of
  // the path's nodes uniformly. Model units either way; normalised afterwards by path_radius_scale.
  bool length_weighted_path_radius = true;
  // Normalisation of the path radii (T2 is their only reader). kMax is the paper; the others
  // are measured in docs/ablation_generality_*.md ("radius_scale" rows).
  PathRadiusScale path_radius_scale = PathRadiusScale::kMax;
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
  // Pairwise average radius along the shortest path, normalised by path_radius_scale (the
  // model's maximum by default: T2, eq. 2); 0 on the diagonal for kRank.
  Eigen::MatrixXd path_radius;
  // Raw (model-unit) scales of the normalisations above, for diagnostics.
  double max_feature_geodesic = 0.0;
  double max_path_radius = 0.0;
  double median_path_radius = 0.0;  // over pairs of distinct features (model units)
  double max_mean_geodesic = 0.0;
};

// Preconditions (std::invalid_argument): a valid, connected graph with at least two feature nodes.
[[nodiscard]] SkeletonDescriptors compute_skeleton_descriptors(
    const SkeletonGraph& graph, const SkeletonDescriptorOptions& options = {});

}  // namespace evbatch
