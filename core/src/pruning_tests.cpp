#include "evbatch/core/pruning_tests.h"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace evbatch {

double relative_difference(double a, double b) {
  const double mean = 0.5 * (a + b);
  if (mean == 0.0) return a == b ? 0.0 : std::numeric_limits<double>::infinity();
  return std::abs(a - b) / mean;
}

bool passes_centricity_test(const FeatureGraph& P, const FeatureGraph& Q, FeaturePair pair,
                            double epsilon_c) {
  return relative_difference(P.centricity[pair.p], Q.centricity[pair.q]) <= epsilon_c;
}

bool passes_path_test(const FeatureGraph& P, const FeatureGraph& Q, FeaturePair candidate,
                      FeaturePair earlier, double epsilon_c) {
  return relative_difference(P.path_length(candidate.p, earlier.p),
                             Q.path_length(candidate.q, earlier.q)) <= epsilon_c &&
         relative_difference(P.path_radius(candidate.p, earlier.p),
                             Q.path_radius(candidate.q, earlier.q)) <= epsilon_c;
}

bool passes_topology_test(const FeatureGraph& P, const FeatureGraph& Q,
                          const std::vector<FeaturePair>& set, FeaturePair candidate) {
  int nearest_p = -1, nearest_q = -1;
  double best_p = std::numeric_limits<double>::infinity();
  double best_q = std::numeric_limits<double>::infinity();
  for (int i = 0; i < static_cast<int>(set.size()); ++i) {
    if (P.is_junction(set[i].p) && P.path_length(candidate.p, set[i].p) < best_p) {
      best_p = P.path_length(candidate.p, set[i].p);
      nearest_p = i;
    }
    if (Q.is_junction(set[i].q) && Q.path_length(candidate.q, set[i].q) < best_q) {
      best_q = Q.path_length(candidate.q, set[i].q);
      nearest_q = i;
    }
  }
  return nearest_p < 0 || nearest_q < 0 || nearest_p == nearest_q;
}

double one_sided_rotation_distortion(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to,
                                     double degenerate_tolerance) {
  if (from.cols() != to.cols() || from.cols() < 3) {
    throw std::invalid_argument("rotation distortion needs at least 3 vectors on each side");
  }
  const Eigen::Matrix3d gram = from * from.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> gram_eigen;
  gram_eigen.computeDirect(gram, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d gram_values = gram_eigen.eigenvalues();  // ascending
  if (!(gram_values(2) > 0.0) ||
      gram_values(0) <= degenerate_tolerance * degenerate_tolerance * gram_values(2)) {
    return std::numeric_limits<double>::infinity();
  }
  // Least-squares map A with A * from ~= to: A = to from^T (from from^T)^-1 (exact for d = 3).
  const Eigen::Matrix3d a = (to * from.transpose()) * gram.inverse();
  const double sign = a.determinant() < 0.0 ? -1.0 : 1.0;
  // ||A - s U V^T||_F = ||Sigma - s I||_F: only the singular values and det's sign are needed.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> ata;
  ata.computeDirect(a.transpose() * a, Eigen::EigenvaluesOnly);
  double sum = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double sigma = std::sqrt(std::max(0.0, ata.eigenvalues()(i)));
    sum += (sigma - sign) * (sigma - sign);
  }
  return std::sqrt(sum);
}

double rotation_distortion(const FeatureGraph& P, const FeatureGraph& Q,
                           const std::vector<FeaturePair>& set, FeaturePair candidate, int d,
                           double degenerate_tolerance) {
  if (d < 3 || static_cast<int>(set.size()) < d) {
    throw std::invalid_argument("rotation distortion needs d >= 3 earlier pairs");
  }
  Eigen::Matrix3Xd from(3, d), to(3, d);
  const int first = static_cast<int>(set.size()) - d;
  for (int i = 0; i < d; ++i) {
    from.col(i) = P.embedded.col(set[first + i].p) - P.embedded.col(candidate.p);
    to.col(i) = Q.embedded.col(set[first + i].q) - Q.embedded.col(candidate.q);
  }
  return std::max(one_sided_rotation_distortion(from, to, degenerate_tolerance),
                  one_sided_rotation_distortion(to, from, degenerate_tolerance));
}

}  // namespace evbatch
