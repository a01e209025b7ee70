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
                      FeaturePair earlier, double epsilon_c, double epsilon_radius) {
  if (epsilon_radius < 0.0) epsilon_radius = epsilon_c;
  return relative_difference(P.path_length(candidate.p, earlier.p),
                             Q.path_length(candidate.q, earlier.q)) <= epsilon_c &&
         relative_difference(P.path_radius(candidate.p, earlier.p),
                             Q.path_radius(candidate.q, earlier.q)) <= epsilon_radius;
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

void RotationMoments::add(const Eigen::Vector3d& p_position, const Eigen::Vector3d& q_position) {
  ++count;
  pp.noalias() += p_position * p_position.transpose();
  qq.noalias() += q_position * q_position.transpose();
  qp.noalias() += q_position * p_position.transpose();
  p += p_position;
  q += q_position;
}

namespace {

constexpr double kSqrt3 = 1.7320508075688772;

bool is_degenerate(const Eigen::Matrix3d& gram, double tolerance) {
  const double third = gram.trace() / 3.0;
  return !(third > 0.0) || !(gram.determinant() > tolerance * tolerance * third * third * third);
}

// Sum of the singular values of a 3x3 matrix without an eigen-decomposition (which costs
// atan2 and sincos). With e1 = sum sigma, e2 = sum sigma_i sigma_j, e3 = sigma1 sigma2 sigma3:
// tr(A^T A) = e1^2 - 2 e2 and I2(A^T A) = e2^2 - 2 e1 e3, so e1 is the largest root of
// f(e) = ((e^2 - tr) / 2)^2 - 2 e3 e - I2. Newton from e = sqrt(3 tr) >= e1 decreases
// monotonically onto it (f is convex and increasing right of the root).
double nuclear_norm(const Eigen::Matrix3d& a) {
  const Eigen::Matrix3d m = a.transpose() * a;
  const double tr = m.trace();
  if (!(tr > 0.0)) return 0.0;
  const double i2 = m(0, 0) * m(1, 1) + m(1, 1) * m(2, 2) + m(0, 0) * m(2, 2) - m(0, 1) * m(1, 0) -
                    m(1, 2) * m(2, 1) - m(0, 2) * m(2, 0);
  const double e3 = std::abs(a.determinant());
  double e = std::sqrt(3.0 * tr);
  for (int iteration = 0; iteration < 64; ++iteration) {
    const double h = 0.5 * (e * e - tr);
    const double f = h * h - 2.0 * e3 * e - i2;
    const double slope = 2.0 * h * e - 2.0 * e3;
    if (!(slope > 0.0) || !(f > 0.0)) break;
    const double next = e - f / slope;
    if (!(next < e)) break;
    e = next;
  }
  return e;
}

// One direction: A = cross * gram^-1 maps the `from` vectors to the `to` vectors. Returns the
// exact RD, or a lower bound above epsilon when a bound already rejects.
double one_direction(const Eigen::Matrix3d& cross, const Eigen::Matrix3d& gram, double epsilon) {
  const Eigen::Matrix3d a = cross * gram.inverse();
  const double det = a.determinant();
  const double norm = a.norm();
  if (det < 0.0 && epsilon < kSqrt3) return kSqrt3;  // a reflection: sum (sigma + 1)^2 >= 3
  const double bound = std::abs(norm - kSqrt3);      // ||A - R|| >= | ||A|| - ||R|| |
  if (bound > epsilon) return bound;
  const double sign = det < 0.0 ? -1.0 : 1.0;
  // ||A - s U V^T||_F^2 = ||Sigma - s I||^2 = ||A||^2 - 2 s sum(sigma) + 3.
  const double squared = norm * norm - 2.0 * sign * nuclear_norm(a) + 3.0;
  return std::sqrt(std::max(0.0, squared));
}
}  // namespace

RotationTest test_rotation_distortion(const RotationMoments& m, const Eigen::Vector3d& cp,
                                      const Eigen::Vector3d& cq, double epsilon_rd,
                                      double degenerate_tolerance) {
  const double n = m.count;
  // sum (p_i - c_p)(p_i - c_p)^T and the like, expanded.
  const Eigen::Matrix3d gram_p = m.pp - cp * m.p.transpose() - m.p * cp.transpose() + n * cp * cp.transpose();
  const Eigen::Matrix3d gram_q = m.qq - cq * m.q.transpose() - m.q * cq.transpose() + n * cq * cq.transpose();
  const Eigen::Matrix3d cross = m.qp - cq * m.p.transpose() - m.q * cp.transpose() + n * cq * cp.transpose();
  RotationTest result;
  if (is_degenerate(gram_p, degenerate_tolerance) || is_degenerate(gram_q, degenerate_tolerance)) {
    result.verdict = RotationVerdict::kDegenerate;
    result.distortion = std::numeric_limits<double>::infinity();
    return result;
  }
  const double forward = one_direction(cross, gram_p, epsilon_rd);
  result.distortion = forward;
  if (!(forward <= epsilon_rd)) {
    result.verdict = RotationVerdict::kDistorted;
    return result;
  }
  const double backward = one_direction(cross.transpose(), gram_q, epsilon_rd);
  result.distortion = std::max(forward, backward);
  result.verdict = result.distortion <= epsilon_rd ? RotationVerdict::kPass : RotationVerdict::kDistorted;
  return result;
}

double one_sided_rotation_distortion(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to,
                                     double degenerate_tolerance) {
  if (from.cols() != to.cols() || from.cols() < 3) {
    throw std::invalid_argument("rotation distortion needs at least 3 vectors on each side");
  }
  const Eigen::Matrix3d gram = from * from.transpose();
  if (is_degenerate(gram, degenerate_tolerance)) return std::numeric_limits<double>::infinity();
  return one_direction(to * from.transpose(), gram, std::numeric_limits<double>::infinity());
}

double rotation_distortion(const FeatureGraph& P, const FeatureGraph& Q,
                           const std::vector<FeaturePair>& set, FeaturePair candidate, int d,
                           double degenerate_tolerance) {
  if (d < 3 || static_cast<int>(set.size()) < d) {
    throw std::invalid_argument("rotation distortion needs d >= 3 earlier pairs");
  }
  RotationMoments moments;
  for (std::size_t i = set.size() - d; i < set.size(); ++i) {
    moments.add(P.embedded.col(set[i].p), Q.embedded.col(set[i].q));
  }
  return test_rotation_distortion(moments, P.embedded.col(candidate.p), Q.embedded.col(candidate.q),
                                  std::numeric_limits<double>::infinity(), degenerate_tolerance)
      .distortion;
}

}  // namespace evbatch
