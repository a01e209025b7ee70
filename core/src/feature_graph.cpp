#include "evbatch/core/feature_graph.h"

#include <chrono>
#include <stdexcept>
#include <string>

#include "evbatch/core/skeletal_geodesics.h"

namespace evbatch {
namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}
// target <- w target + (1 - w) |x_i - x_j| (see FeatureGraphOptions::geodesic_weight).
void blend_with_euclidean(Eigen::MatrixXd& target, const Eigen::Matrix3Xd& x, double w) {
  if (w == 1.0) return;
  for (Eigen::Index i = 0; i < x.cols(); ++i) {
    for (Eigen::Index j = 0; j < x.cols(); ++j) {
      target(i, j) = w * target(i, j) + (1.0 - w) * (x.col(i) - x.col(j)).norm();
    }
  }
}
}  // namespace

void FeatureGraphOptions::validate() const {
  if (!(geodesic_weight >= 0.0 && geodesic_weight <= 1.0)) {
    throw std::invalid_argument("features: geodesic_weight must be in [0, 1]");
  }
  mds.validate();
  chirality.validate();
}

void FeatureGraph::validate() const {
  const int f = size();
  const auto fs = static_cast<Eigen::Index>(f);
  if (junction_count < 0 || junction_count > f) {
    throw std::invalid_argument("feature graph: junction_count out of range");
  }
  for (int i = 0; i < f; ++i) {
    if ((kind[i] == FeatureKind::kJunction) != (i < junction_count)) {
      throw std::invalid_argument("feature graph: junctions must precede terminals (feature " +
                                  std::to_string(i) + ")");
    }
  }
  if (static_cast<int>(centricity.size()) != f || static_cast<int>(radius.size()) != f ||
      static_cast<int>(skeletal_index.size()) != f || path_length.rows() != fs ||
      path_length.cols() != fs || path_radius.rows() != fs || path_radius.cols() != fs ||
      position.cols() != fs || embedded.cols() != fs) {
    throw std::invalid_argument("feature graph: descriptor sizes do not match the feature count");
  }
  if (!chirality.empty() && static_cast<int>(chirality.size()) != fs) {
    throw std::invalid_argument("feature graph: chirality size does not match the feature count");
  }
  for (const double c : chirality) {
    if (!(c >= -1.0 && c <= 1.0)) throw std::invalid_argument("feature graph: chirality outside [-1, 1]");
  }
  if (leaving.size() != 0 && (leaving.cols() != fs || !leaving.allFinite())) {
    throw std::invalid_argument("feature graph: leaving directions do not match the feature count");
  }
  if (!path_length.allFinite() || !path_radius.allFinite() || !embedded.allFinite()) {
    throw std::invalid_argument("feature graph: non-finite descriptors");
  }
}

FeatureGraphResult build_feature_graph(const SkeletonGraph& skeleton,
                                       const FeatureGraphOptions& options) {
  options.validate();
  FeatureGraphResult result;
  auto start = std::chrono::steady_clock::now();
  const SkeletonDescriptors descriptors = compute_skeleton_descriptors(skeleton, options.descriptors);
  result.descriptor_seconds = seconds_since(start);

  FeatureGraph& g = result.graph;
  const int f = descriptors.features.size();
  g.kind = descriptors.features.kind;
  g.junction_count = descriptors.features.junction_count;
  g.skeletal_index = descriptors.features.skeletal_index;
  g.centricity = descriptors.centricity;
  g.path_length = descriptors.path_length;
  g.path_radius = descriptors.path_radius;
  g.radius.resize(f);
  g.position.resize(3, f);
  for (int i = 0; i < f; ++i) {
    const SkeletonNode& node = skeleton.nodes[g.skeletal_index[i]];
    g.radius[i] = node.radius;
    g.position.col(i) = node.position;
  }
  g.chirality = terminal_chirality(skeleton, descriptors.features, options.chirality, &g.leaving);

  start = std::chrono::steady_clock::now();
  if (!options.pose_normalise) {
    g.embedded = g.position.colwise() - g.position.rowwise().mean();
    g.embedded /= descriptors.max_feature_geodesic;
    result.mds.converged = true;
  } else if (options.embed_all_skeletal_nodes) {
    const int n = skeleton.node_count();
    Eigen::Matrix3Xd initial(3, n);
    for (int v = 0; v < n; ++v) initial.col(v) = skeleton.nodes[v].position;
    Eigen::MatrixXd target = all_pairs_skeletal_geodesics(skeleton);
    blend_with_euclidean(target, initial, options.geodesic_weight);
    result.mds = mds_embedding(target, initial, options.mds);
    g.embedded.resize(3, f);
    for (int i = 0; i < f; ++i) g.embedded.col(i) = result.mds.positions.col(g.skeletal_index[i]);
    // Re-centre on the feature nodes so both models' feature sets share an origin convention.
    g.embedded = g.embedded.colwise() - g.embedded.rowwise().mean();
  } else {
    Eigen::MatrixXd target(f, f);
    for (int i = 0; i < f; ++i) {
      for (int j = 0; j < f; ++j) target(i, j) = descriptors.path_length(i, j);
    }
    blend_with_euclidean(target, g.position, options.geodesic_weight);
    result.mds = mds_embedding(target, g.position, options.mds);
    g.embedded = result.mds.positions;
  }
  result.mds.positions.resize(3, 0);
  result.mds_seconds = seconds_since(start);
  return result;
}

}  // namespace evbatch
