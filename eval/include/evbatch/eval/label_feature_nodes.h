#pragma once
// Step 1 of the scoring protocol (docs/ground_truth.md): give skeleton feature nodes the names of
// nearby landmarks of the same kind, greedily by increasing distance. Pure: no I/O.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "evbatch/core/skeleton_graph.h"
#include "evbatch/eval/landmarks.h"

namespace evbatch::eval {

struct LabellingOptions {
  // Largest landmark-to-node distance that still labels, as a fraction of the mesh's bounding-box
  // diagonal (dimensionless; the dataset README's tau).
  double tau = 0.1;

  // Throws std::invalid_argument ("labelling: tau ...") unless tau is finite and > 0.
  void validate() const;
};

struct LabellingResult {
  std::vector<std::string> labels;       // per feature node: landmark name, or "" (unlabelled)
  std::vector<int> landmark_of_feature;  // per feature node: landmark index, or -1
  std::vector<int> feature_of_landmark;  // per landmark: feature index, or -1
  std::vector<double> distance;          // per feature node: distance to its landmark, or 0
  double max_distance = 0.0;             // tau x bbox diagonal, model units
  long candidate_pairs = 0;              // same-kind (landmark, node) pairs within max_distance
  int labelled_count = 0;                // feature nodes that got a name
};

// Feature positions are in the ORIGINAL model coordinates (those of the mesh file and the
// landmarks). Over all (landmark, same-kind feature) pairs with distance <= tau * bbox_diagonal, in
// order of (distance, landmark index, feature index), a pair labels when both are still free.
// Throws std::invalid_argument on size mismatches, non-finite positions, bbox_diagonal not finite
// and > 0, or tau not finite and >= 0.
[[nodiscard]] LabellingResult label_feature_nodes_with_diagnostics(
    const std::vector<Eigen::Vector3d>& feature_positions,
    const std::vector<FeatureKind>& feature_kinds, const LandmarkSet& landmarks,
    const std::vector<Eigen::Vector3d>& landmark_points, double bbox_diagonal,
    const LabellingOptions& options = {});

// The labels of label_feature_nodes_with_diagnostics.
[[nodiscard]] std::vector<std::string> label_feature_nodes(
    const std::vector<Eigen::Vector3d>& feature_positions,
    const std::vector<FeatureKind>& feature_kinds, const LandmarkSet& landmarks,
    const std::vector<Eigen::Vector3d>& landmark_points, double bbox_diagonal,
    const LabellingOptions& options = {});

}  // namespace evbatch::eval
