#include "evbatch/core/mds_embedding.h"

#include <cmath>
#include <stdexcept>

namespace evbatch {
namespace {

// Raw stress sum_{i<j} (d_ij(X) - delta_ij)^2.
double raw_stress(const Eigen::Matrix3Xd& x, const Eigen::MatrixXd& delta) {
  const Eigen::Index n = x.cols();
  double stress = 0.0;
  for (Eigen::Index j = 1; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      const double r = (x.col(i) - x.col(j)).norm() - delta(i, j);
      stress += r * r;
    }
  }
  return stress;
}

}  // namespace

void MdsOptions::validate() const {
  if (max_iterations < 0) throw std::invalid_argument("mds: max_iterations must be >= 0");
  if (!(std::isfinite(relative_stress_tolerance) && relative_stress_tolerance >= 0.0)) {
    throw std::invalid_argument("mds: relative_stress_tolerance must be finite and >= 0");
  }
}

MdsResult mds_embedding(const Eigen::MatrixXd& target_distance, const Eigen::Matrix3Xd& initial,
                        const MdsOptions& options) {
  const Eigen::Index n = initial.cols();
  if (target_distance.rows() != n || target_distance.cols() != n) {
    throw std::invalid_argument("mds_embedding: distance matrix size does not match the points");
  }
  if (!target_distance.allFinite() || !initial.allFinite()) {
    throw std::invalid_argument("mds_embedding: non-finite distances or positions");
  }
  options.validate();
  MdsResult result;
  double delta_squared = 0.0;
  for (Eigen::Index j = 1; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) delta_squared += target_distance(i, j) * target_distance(i, j);
  }
  Eigen::Matrix3Xd x = initial.colwise() - initial.rowwise().mean();
  if (n < 2 || delta_squared == 0.0) {
    result.positions = x;
    result.converged = true;
    return result;
  }
  // Start at the scale that best fits the target distances, so the first Guttman steps do not
  // mostly fix the scale (the minimiser of stress over a uniform scale of X has this closed form).
  double numerator = 0.0, denominator = 0.0;
  for (Eigen::Index j = 1; j < n; ++j) {
    for (Eigen::Index i = 0; i < j; ++i) {
      const double d = (x.col(i) - x.col(j)).norm();
      numerator += d * target_distance(i, j);
      denominator += d * d;
    }
  }
  if (denominator > 0.0) x *= numerator / denominator;

  double stress = raw_stress(x, target_distance);
  result.initial_stress = std::sqrt(stress / delta_squared);
  Eigen::Matrix3Xd next(3, n);
  for (int iteration = 0; iteration < options.max_iterations; ++iteration) {
    // Guttman transform with unit weights: X <- (1/n) B(X) X, where
    // B_ij = -delta_ij / d_ij (i != j, d_ij > 0), B_ii = -sum_{j != i} B_ij.
    next.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      double diagonal = 0.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (j == i) continue;
        const double d = (x.col(i) - x.col(j)).norm();
        if (d <= 0.0) continue;
        const double b = target_distance(i, j) / d;
        sum -= b * x.col(j);
        diagonal += b;
      }
      next.col(i) = (sum + diagonal * x.col(i)) / static_cast<double>(n);
    }
    x.swap(next);
    const double new_stress = raw_stress(x, target_distance);
    result.iterations = iteration + 1;
    const double change = stress > 0.0 ? (stress - new_stress) / stress : 0.0;
    stress = new_stress;
    if (change < options.relative_stress_tolerance) {
      result.converged = true;
      break;
    }
  }
  result.final_stress = std::sqrt(stress / delta_squared);
  x = x.colwise() - x.rowwise().mean();
  if (options.normalise_size) {
    result.scale = target_distance.maxCoeff();
    x /= result.scale;
  }
  result.positions = x;
  return result;
}

}  // namespace evbatch
