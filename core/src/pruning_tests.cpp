#include "evbatch/core/pruning_tests.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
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
  // Welford: with d = x - m (old mean), m' = m + d / (n + 1) and S' = S + n / (n + 1) d d^T.
  // Reciprocals of small counts from a table: a division per push is on the search's path.
  static constexpr auto kReciprocal = [] {
    std::array<double, 65> table{};
    for (int i = 1; i < 65; ++i) table[i] = 1.0 / i;
    return table;
  }();
  const double before = count;
  ++count;
  const double inverse = count < 65 ? kReciprocal[count] : 1.0 / count;
  const double weight = before * inverse;
  const double dp[3] = {p_position[0] - mean_p[0], p_position[1] - mean_p[1], p_position[2] - mean_p[2]};
  const double dq[3] = {q_position[0] - mean_q[0], q_position[1] - mean_q[1], q_position[2] - mean_q[2]};
  for (int i = 0; i < 3; ++i) {
    mean_p[i] += dp[i] * inverse;
    mean_q[i] += dq[i] * inverse;
  }
  static constexpr int kRow[6] = {0, 0, 0, 1, 1, 2};
  static constexpr int kCol[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; ++k) {
    scatter_pp[k] += weight * dp[kRow[k]] * dp[kCol[k]];
    scatter_qq[k] += weight * dq[kRow[k]] * dq[kCol[k]];
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) scatter_qp[3 * r + c] += weight * dq[r] * dp[c];
  }
}

namespace {

constexpr double kSqrt3 = 1.7320508075688772;

// Adjugate (same packed layout xx xy xz yy yz zz) and determinant of a symmetric 3x3 matrix.
inline double symmetric_adjugate(const double g[6], double adj[6]) {
  adj[0] = g[3] * g[5] - g[4] * g[4];
  adj[1] = g[2] * g[4] - g[1] * g[5];
  adj[2] = g[1] * g[4] - g[2] * g[3];
  adj[3] = g[0] * g[5] - g[2] * g[2];
  adj[4] = g[1] * g[2] - g[0] * g[4];
  adj[5] = g[0] * g[3] - g[1] * g[1];
  return g[0] * adj[0] + g[1] * adj[1] + g[2] * adj[2];
}

// Entry (r, c) of a packed symmetric matrix.
inline double packed(const double s[6], int r, int c) {
  static constexpr int kIndex[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  return s[kIndex[r][c]];
}

// Nearly coplanar vectors: det(G) <= tolerance^2 (tr G / 3)^3.
inline bool is_degenerate(const double g[6], double det, double tolerance) {
  const double third = (g[0] + g[3] + g[5]) / 3.0;
  return !(third > 0.0) || !(det > tolerance * tolerance * third * third * third);
}

struct DirectionResult {
  bool pass = false;
  double distortion = 0.0;  // exact when asked for, else a lower bound
};

// RD = ||A - s R||_F of a row-major 3x3 A, R its polar rotation, s = sign det A; decides
// RD <= epsilon without computing RD. With sigma_i the singular values, e1 = sum sigma,
// e2 = sum sigma_i sigma_j, e3 = prod sigma: RD^2 = tr - 2 s e1 + 3 where tr = ||A||^2 =
// e1^2 - 2 e2, and e2^2 = I2 + 2 e1 e3 with I2 = ||cof A||^2 (the squared 2x2 minors,
// Cauchy-Binet). So e1 is the fixed point of F(e) = sqrt(tr + 2 sqrt(I2 + 2 e3 e)), where
// F' = e3 / (F sqrt(I2 + 2 e3 e)) <= e3 / sqrt(tr I2) <= 1/3 (AM-GM) on e >= 0: F(e) - e is
// strictly decreasing, hence t <= e1 exactly when F(t) >= t, i.e. when t^2 <= tr or
// 4 (I2 + 2 e3 t) >= (t^2 - tr)^2. RD <= epsilon is such a comparison of e1 with a threshold
// t: polynomial arithmetic, no square root, no eigen-decomposition. `exact` also computes RD,
// iterating F from both sides (a digit per step).
inline DirectionResult decide_direction(const double a[9], double epsilon, bool exact) {
  const double tr = a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3] + a[4] * a[4] +
                    a[5] * a[5] + a[6] * a[6] + a[7] * a[7] + a[8] * a[8];
  const double c0 = a[4] * a[8] - a[5] * a[7], c1 = a[5] * a[6] - a[3] * a[8],
               c2 = a[3] * a[7] - a[4] * a[6];
  const double det = a[0] * c0 + a[1] * c1 + a[2] * c2;
  // Cheap rejections first: a reflection costs sum (sigma + 1)^2 >= 3, and
  // RD = ||A - s R|| >= | ||A|| - sqrt(3) |.
  if (!exact) {
    if (det < 0.0 && epsilon < kSqrt3) return {false, kSqrt3};
    const double above = kSqrt3 + epsilon;
    const double below = kSqrt3 - epsilon;
    if (tr > above * above || (below > 0.0 && tr < below * below)) {
      return {false, std::abs(std::sqrt(tr) - kSqrt3)};
    }
  }
  const double c3 = a[2] * a[7] - a[1] * a[8], c4 = a[0] * a[8] - a[2] * a[6],
               c5 = a[1] * a[6] - a[0] * a[7], c6 = a[1] * a[5] - a[2] * a[4],
               c7 = a[2] * a[3] - a[0] * a[5], c8 = a[0] * a[4] - a[1] * a[3];
  const double i2 = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3 + c4 * c4 + c5 * c5 + c6 * c6 +
                    c7 * c7 + c8 * c8;
  const double e3 = std::abs(det);
  const double sign = det < 0.0 ? -1.0 : 1.0;
  // F(t) >= t, i.e. t <= e1.
  const auto at_most_e1 = [&](double t) {
    const double excess = t * t - tr;
    return t <= 0.0 || excess <= 0.0 || 4.0 * (i2 + 2.0 * e3 * t) >= excess * excess;
  };
  if (!exact) {
    const double epsilon2 = epsilon * epsilon;
    // s = +1: pass iff e1 >= (tr + 3 - eps^2) / 2; s = -1: pass iff e1 <= (eps^2 - tr - 3) / 2.
    bool pass = false;
    if (sign > 0.0) {
      pass = at_most_e1(0.5 * (tr + 3.0 - epsilon2));
    } else {
      // e1 <= t exactly when not t < e1, i.e. not F(t) > t.
      const double t = 0.5 * (epsilon2 - tr - 3.0);
      const double excess = t * t - tr;
      pass = !(t < 0.0 || excess < 0.0 || 4.0 * (i2 + 2.0 * e3 * t) > excess * excess);
    }
    return {pass, det < 0.0 ? kSqrt3 : 0.0};  // no RD needed: only a trivial lower bound
  }
  double low = std::sqrt(tr + 2.0 * std::sqrt(i2));
  double high = kSqrt3 * std::sqrt(tr);
  for (int iteration = 0; iteration < 80 && high - low > 4e-16 * high; ++iteration) {
    high = std::sqrt(tr + 2.0 * std::sqrt(i2 + 2.0 * e3 * high));
    low = std::sqrt(tr + 2.0 * std::sqrt(i2 + 2.0 * e3 * low));
  }
  const double rd = std::sqrt(std::max(0.0, tr + 3.0 - sign * (high + low)));
  return {rd <= epsilon, rd};
}

}  // namespace

RotationTest test_rotation_distortion(const RotationMoments& m, const Eigen::Vector3d& cp,
                                      const Eigen::Vector3d& cq, double epsilon_rd,
                                      double degenerate_tolerance) {
  // With u = c_p - mean_p and v = c_q - mean_q: sum (p_i - c_p)(p_i - c_p)^T = S_pp + n u u^T,
  // and likewise for the q side and the cross term K = sum (q_i - c_q)(p_i - c_p)^T.
  const double n = m.count;
  const double u[3] = {cp[0] - m.mean_p[0], cp[1] - m.mean_p[1], cp[2] - m.mean_p[2]};
  const double v[3] = {cq[0] - m.mean_q[0], cq[1] - m.mean_q[1], cq[2] - m.mean_q[2]};
  double gram_p[6], gram_q[6], cross[9];
  static constexpr int kRow[6] = {0, 0, 0, 1, 1, 2};
  static constexpr int kCol[6] = {0, 1, 2, 1, 2, 2};
  for (int k = 0; k < 6; ++k) {
    gram_p[k] = m.scatter_pp[k] + n * u[kRow[k]] * u[kCol[k]];
    gram_q[k] = m.scatter_qq[k] + n * v[kRow[k]] * v[kCol[k]];
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) cross[3 * r + c] = m.scatter_qp[3 * r + c] + n * v[r] * u[c];
  }
  double adj_p[6], adj_q[6];
  const double det_p = symmetric_adjugate(gram_p, adj_p);
  const double det_q = symmetric_adjugate(gram_q, adj_q);
  RotationTest result;
  if (is_degenerate(gram_p, det_p, degenerate_tolerance) ||
      is_degenerate(gram_q, det_q, degenerate_tolerance)) {
    result.verdict = RotationVerdict::kDegenerate;
    result.distortion = std::numeric_limits<double>::infinity();
    return result;
  }
  // Forward A_pq = K G_p^-1 (maps the p vectors onto the q vectors) and A_qp = K^T G_q^-1,
  // both formed before either is decided: independent work the CPU overlaps.
  double a[9], b[9];
  const double inverse_p = 1.0 / det_p;
  const double inverse_q = 1.0 / det_q;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      a[3 * r + c] = (cross[3 * r] * packed(adj_p, 0, c) + cross[3 * r + 1] * packed(adj_p, 1, c) +
                      cross[3 * r + 2] * packed(adj_p, 2, c)) *
                     inverse_p;
      b[3 * r + c] = (cross[r] * packed(adj_q, 0, c) + cross[3 + r] * packed(adj_q, 1, c) +
                      cross[6 + r] * packed(adj_q, 2, c)) *
                     inverse_q;
    }
  }
  const bool exact = !(epsilon_rd < std::numeric_limits<double>::infinity());
  const DirectionResult forward = decide_direction(a, epsilon_rd, exact);
  result.distortion = forward.distortion;
  if (!forward.pass) {
    result.verdict = RotationVerdict::kDistorted;
    return result;
  }
  const DirectionResult backward = decide_direction(b, epsilon_rd, exact);
  result.distortion = std::max(forward.distortion, backward.distortion);
  result.verdict = backward.pass ? RotationVerdict::kPass : RotationVerdict::kDistorted;
  return result;
}

double one_sided_rotation_distortion(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to,
                                     double degenerate_tolerance) {
  if (from.cols() != to.cols() || from.cols() < 3) {
    throw std::invalid_argument("rotation distortion needs at least 3 vectors on each side");
  }
  const Eigen::Matrix3d gram = from * from.transpose();
  const double packed_gram[6] = {gram(0, 0), gram(0, 1), gram(0, 2),
                                 gram(1, 1), gram(1, 2), gram(2, 2)};
  double adj[6];
  const double det = symmetric_adjugate(packed_gram, adj);
  if (is_degenerate(packed_gram, det, degenerate_tolerance)) {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::Matrix3d map = to * from.transpose() * gram.inverse();
  double a[9];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[3 * r + c] = map(r, c);
  }
  return decide_direction(a, std::numeric_limits<double>::infinity(), true).distortion;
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
