#include "evbatch/core/pruning_tests.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "internal/rotation_kernel.h"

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

double chirality_product(const FeatureGraph& P, const FeatureGraph& Q, FeaturePair pair) {
  if (P.chirality.empty() || Q.chirality.empty()) return 0.0;
  return P.chirality[pair.p] * Q.chirality[pair.q];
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
  const double dp[3] = {p_position[0] - mean_p[0], p_position[1] - mean_p[1],
                        p_position[2] - mean_p[2]};
  const double dq[3] = {q_position[0] - mean_q[0], q_position[1] - mean_q[1],
                        q_position[2] - mean_q[2]};
  for (int i = 0; i < 3; ++i) {
    mean_p[i] += dp[i] * inverse;
    mean_q[i] += dq[i] * inverse;
  }
  for (int k = 0; k < 6; ++k) {
    using internal::kPackedCol, internal::kPackedRow;
    scatter_pp[k] += weight * dp[kPackedRow[k]] * dp[kPackedCol[k]];
    scatter_qq[k] += weight * dq[kPackedRow[k]] * dq[kPackedCol[k]];
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) scatter_qp[3 * r + c] += weight * dq[r] * dp[c];
  }
}

RotationTest test_rotation_distortion(const RotationMoments& m, const Eigen::Vector3d& cp,
                                      const Eigen::Vector3d& cq, double epsilon_rd,
                                      double degenerate_tolerance) {
  return internal::test_rotation(m, cp.data(), cq.data(), epsilon_rd, degenerate_tolerance);
}

double one_sided_rotation_distortion(const Eigen::Matrix3Xd& from, const Eigen::Matrix3Xd& to,
                                     double degenerate_tolerance) {
  if (from.cols() != to.cols() || from.cols() < 3) {
    throw std::invalid_argument("rotation distortion needs at least 3 vectors on each side");
  }
  const Eigen::Matrix3d gram = from * from.transpose();
  if (internal::is_degenerate(gram.trace(), gram.determinant(), degenerate_tolerance)) {
    return std::numeric_limits<double>::infinity();
  }
  const Eigen::Matrix3d map = to * from.transpose() * gram.inverse();
  double a[9];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[3 * r + c] = map(r, c);
  }
  const internal::MapInvariants<double> x = internal::map_invariants(a);
  return internal::decide_direction(x.tr, x.i2, x.det, std::numeric_limits<double>::infinity(),
                                    true)
      .distortion;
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

namespace {

void batch_scalar(const RotationRequest* requests, int count, double epsilon_rd,
                  double degenerate_tolerance, RotationVerdict* verdicts) {
  for (int i = 0; i < count; ++i) {
    internal::test_rotation_one(requests[i], epsilon_rd, degenerate_tolerance, verdicts + i);
  }
}

#if defined(EVBATCH_HAVE_VECTOR_DOUBLES)
// One entry point per instruction set; `flatten` inlines every call inside it (the kernels are
// also always_inline), so each is compiled whole for its target: none of its code leaks into
// functions that run on CPUs without it, and no vector crosses a call between two ISAs.
__attribute__((flatten)) void batch_sse2(const RotationRequest* requests, int count,
                                         double epsilon_rd, double degenerate_tolerance,
                                         RotationVerdict* verdicts) {
  internal::test_rotation_all_lanes<internal::Double2, 2>(requests, count, epsilon_rd,
                                                          degenerate_tolerance, verdicts);
}

#if defined(__x86_64__)
#define EVBATCH_HAVE_X86_DISPATCH 1
__attribute__((target("avx2"), flatten)) void batch_avx2(const RotationRequest* requests, int count,
                                                         double epsilon_rd,
                                                         double degenerate_tolerance,
                                                         RotationVerdict* verdicts) {
  internal::test_rotation_all_lanes<internal::Double4, 4>(requests, count, epsilon_rd,
                                                          degenerate_tolerance, verdicts);
}

__attribute__((target("avx512f"), flatten)) void batch_avx512(const RotationRequest* requests,
                                                              int count, double epsilon_rd,
                                                              double degenerate_tolerance,
                                                              RotationVerdict* verdicts) {
  internal::test_rotation_all_lanes<internal::Double8, 8>(requests, count, epsilon_rd,
                                                          degenerate_tolerance, verdicts);
}
#endif
#endif

int detect_widest_lanes() {
#if defined(EVBATCH_HAVE_X86_DISPATCH)
  __builtin_cpu_init();  // in case this runs before libgcc's own initialisation
  if (__builtin_cpu_supports("avx512f")) return 8;
  if (__builtin_cpu_supports("avx2")) return 4;
#endif
#if defined(EVBATCH_HAVE_VECTOR_DOUBLES)
  return 2;
#else
  return 1;
#endif
}

internal::RotationBatchFunction batch_function(int lanes) {
  switch (lanes) {
#if defined(EVBATCH_HAVE_X86_DISPATCH)
    case 8:
      return batch_avx512;
    case 4:
      return batch_avx2;
#endif
#if defined(EVBATCH_HAVE_VECTOR_DOUBLES)
    case 2:
      return batch_sse2;
#endif
    default:
      return batch_scalar;
  }
}

}  // namespace

int widest_rotation_lanes() {
  static const int widest = detect_widest_lanes();
  return widest;
}

namespace internal {
RotationBatchFunction rotation_batch_function(int lanes, double epsilon_rd) {
  if (!is_rotation_lane_count(lanes)) {
    throw std::invalid_argument("T4 lanes must be 0, 1, 2, 4 or 8, not " + std::to_string(lanes));
  }
  if (is_exact(epsilon_rd)) return batch_scalar;  // RD itself: one at a time
  // 0: AVX2's 4 lanes even where AVX-512 is offered: on the Zen 4 this was measured on, the
  // 8-lane kernel was slower (512-bit operations run as two 256-bit halves).
  const int widest = widest_rotation_lanes();
  const int width = lanes == 0 ? std::min(widest, 4) : std::min(lanes, widest);
  return batch_function(width);
}
}  // namespace internal

void test_rotation_batch(std::span<const RotationRequest> requests, double epsilon_rd,
                         double degenerate_tolerance, std::span<RotationVerdict> verdicts,
                         int lanes) {
  if (verdicts.size() < requests.size()) {
    throw std::invalid_argument("test_rotation_batch: fewer verdict slots than requests");
  }
  if (requests.size() > static_cast<std::size_t>(std::numeric_limits<int>::max())) {
    throw std::invalid_argument("test_rotation_batch: more than INT_MAX requests");
  }
  for (const RotationRequest& r : requests) {
    if (r.moments == nullptr || r.candidate_p == nullptr || r.candidate_q == nullptr) {
      throw std::invalid_argument("test_rotation_batch: a request with a null pointer");
    }
  }
  internal::rotation_batch_function(lanes, epsilon_rd)(
      requests.data(), static_cast<int>(requests.size()), epsilon_rd, degenerate_tolerance,
      verdicts.data());
}

}  // namespace evbatch
