#include "evbatch/eval/label_feature_nodes.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

#include "evbatch/eval/text_format.h"

namespace evbatch::eval {
namespace {

void require(bool condition, const std::string& problem) {
  if (!condition) throw std::invalid_argument("label_feature_nodes: " + problem);
}

struct Candidate {
  double distance;
  int landmark;
  int feature;
};

}  // namespace

void LabellingOptions::validate() const {
  if (!(std::isfinite(tau) && tau > 0.0)) {
    throw std::invalid_argument("labelling: tau must be finite and > 0, got " + format_fixed(tau, 6));
  }
}

LabellingResult label_feature_nodes_with_diagnostics(
    const std::vector<Eigen::Vector3d>& feature_positions,
    const std::vector<FeatureKind>& feature_kinds, const LandmarkSet& landmarks,
    const std::vector<Eigen::Vector3d>& landmark_points, double bbox_diagonal,
    const LabellingOptions& options) {
  require(feature_positions.size() == feature_kinds.size(),
          std::to_string(feature_positions.size()) + " feature positions but " +
              std::to_string(feature_kinds.size()) + " feature kinds");
  require(landmark_points.size() == landmarks.landmarks.size(),
          std::to_string(landmarks.landmarks.size()) + " landmarks of model \"" + landmarks.model +
              "\" but " + std::to_string(landmark_points.size()) + " landmark points");
  require(std::isfinite(bbox_diagonal) && bbox_diagonal > 0.0,
          "bounding-box diagonal must be finite and > 0, got " + format_fixed(bbox_diagonal, 6));
  options.validate();
  for (std::size_t f = 0; f < feature_positions.size(); ++f) {
    require(feature_positions[f].allFinite(),
            "feature " + std::to_string(f) + " has a non-finite position");
  }
  for (std::size_t l = 0; l < landmark_points.size(); ++l) {
    require(landmark_points[l].allFinite(),
            "landmark \"" + landmarks.landmarks[l].name + "\" has a non-finite position");
  }

  const int feature_count = static_cast<int>(feature_positions.size());
  const int landmark_count = static_cast<int>(landmark_points.size());
  LabellingResult result;
  result.max_distance = options.tau * bbox_diagonal;
  result.labels.assign(feature_count, std::string());
  result.landmark_of_feature.assign(feature_count, -1);
  result.feature_of_landmark.assign(landmark_count, -1);
  result.distance.assign(feature_count, 0.0);

  std::vector<Candidate> candidates;
  for (int l = 0; l < landmark_count; ++l) {
    for (int f = 0; f < feature_count; ++f) {
      if (feature_kinds[f] != landmarks.landmarks[l].kind) continue;
      const double distance = (feature_positions[f] - landmark_points[l]).norm();
      if (distance <= result.max_distance) candidates.push_back({distance, l, f});
    }
  }
  result.candidate_pairs = static_cast<long>(candidates.size());
  // A total order, so the outcome never depends on the sort implementation.
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    return std::tie(x.distance, x.landmark, x.feature) <
           std::tie(y.distance, y.landmark, y.feature);
  });
  for (const Candidate& c : candidates) {
    if (result.feature_of_landmark[c.landmark] >= 0 || result.landmark_of_feature[c.feature] >= 0) {
      continue;
    }
    result.feature_of_landmark[c.landmark] = c.feature;
    result.landmark_of_feature[c.feature] = c.landmark;
    result.labels[c.feature] = landmarks.landmarks[c.landmark].name;
    result.distance[c.feature] = c.distance;
    ++result.labelled_count;
  }
  return result;
}

std::vector<std::string> label_feature_nodes(const std::vector<Eigen::Vector3d>& feature_positions,
                                             const std::vector<FeatureKind>& feature_kinds,
                                             const LandmarkSet& landmarks,
                                             const std::vector<Eigen::Vector3d>& landmark_points,
                                             double bbox_diagonal,
                                             const LabellingOptions& options) {
  return label_feature_nodes_with_diagnostics(feature_positions, feature_kinds, landmarks,
                                              landmark_points, bbox_diagonal, options)
      .labels;
}

}  // namespace evbatch::eval
