#pragma once
// The four pruning tests of the electors search (paper §4.2), one function each, evaluated
// directly from their definitions. The depth-first search precomputes T1 and T2 into bit sets
// and keeps T3 as bit sets per junction push; these plain forms are its reference.

#include <Eigen/Core>
#include <span>
#include <vector>

#include "evbatch/core/feature_graph.h"

namespace evbatch {

// |a - b| / ((a + b) / 2); 0 when both are 0 (equal values never differ).
[[nodiscard]] double relative_difference(double a, double b);

// T1 node centricity: keep (p, q) when the relative centricity difference is <= epsilon_c.
[[nodiscard]] bool passes_centricity_test(const FeatureGraph& P, const FeatureGraph& Q,
                                          FeaturePair pair, double epsilon_c);

// T2 path length and path radius (eqs. 1, 2) between the candidate and one earlier pair.
// epsilon_radius < 0 uses epsilon_c for the radius test too (the paper's choice).
[[nodiscard]] bool passes_path_test(const FeatureGraph& P, const FeatureGraph& Q,
                                    FeaturePair candidate, FeaturePair earlier, double epsilon_c,
                                    double epsilon_radius = -1.0);

// The mirror veto's term for one pair: chi_p chi_q (terminal_chirality.h; 0 for junctions, and
// when either graph has no chirality). Its sum over an elector is negative for a mirror image.
[[nodiscard]] double chirality_product(const FeatureGraph& P, const FeatureGraph& Q, FeaturePair pair);

// T3 local topology: the closest junctions (by skeletal geodesic) of p_k and q_k among the nodes
// already in the set must form one of its pairs, when both exist. Ties: the earlier pair wins.
[[nodiscard]] bool passes_topology_test(const FeatureGraph& P, const FeatureGraph& Q,
                                        const std::vector<FeaturePair>& set, FeaturePair candidate);

// T4 rotation distortion RD = max(RD_pq, RD_qp) of the best-fit linear map between the vectors
// from the candidate to the last d pairs of the set, in the pose-normalised embedding.
// RD_pq = ||A_pq - R_pq||_F with R_pq the polar rotation, negated when det = -1 (a reflection
// then costs at least 2 sqrt(3)). +infinity when either side's vectors are (nearly) coplanar
// (see test_rotation_distortion): the map is then undetermined.
[[nodiscard]] double rotation_distortion(const FeatureGraph& P, const FeatureGraph& Q,
                                         const std::vector<FeaturePair>& set, FeaturePair candidate,
                                         int d, double degenerate_tolerance = 1e-6);

// RD of the linear map taking columns of `from` to columns of `to` (3 x d each), one direction.
// Exposed for tests; returns +infinity when `from` is rank deficient.
[[nodiscard]] double one_sided_rotation_distortion(const Eigen::Matrix3Xd& from,
                                                   const Eigen::Matrix3Xd& to,
                                                   double degenerate_tolerance = 1e-6);

// T4 from the centred first and second moments of the earlier pairs' embedded positions, so
// that a candidate c costs O(1) fixed-size 3x3 work however many pairs the fit uses: with
// x_i = p_i - c_p, sum x x^T = S_pp + n (m_p - c_p)(m_p - c_p)^T (S the centred scatter, m the
// mean), and likewise for sum y y^T and sum y x^T. add() updates means and scatters in one
// pass (Welford), so a depth-first search keeps them per depth at O(1) per push. The search
// and the breadth-first reference add pairs in path order, so both compute bit-identical
// values. Plain arrays: this is the search's inner loop.
struct RotationMoments {
  int count = 0;
  double mean_p[3] = {0, 0, 0};
  double mean_q[3] = {0, 0, 0};
  double scatter_pp[6] = {0, 0, 0, 0, 0, 0};  // sum (p - m_p)(p - m_p)^T: xx xy xz yy yz zz
  double scatter_qq[6] = {0, 0, 0, 0, 0, 0};  // the same for q
  double scatter_qp[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // sum (q - m_q)(p - m_p)^T, row-major
  void add(const Eigen::Vector3d& p_position, const Eigen::Vector3d& q_position);
};

enum class RotationVerdict { kPass, kDistorted, kDegenerate };

struct RotationTest {
  RotationVerdict verdict = RotationVerdict::kPass;
  // RD_Omega when epsilon_rd is +infinity; otherwise only a lower bound on it (the verdict is
  // decided without RD: see below).
  double distortion = 0.0;
};

// Decides RD <= epsilon_rd. A degenerate fit (either side's vectors nearly coplanar:
// det(G) <= tolerance^2 (tr G / 3)^3 for G = sum x x^T) is its own verdict. The decision is
// exact but never needs RD itself: with e1 = sum of A's singular values,
// RD^2 = ||A||_F^2 - 2 s e1 + 3 (s = sign det A), so RD <= eps is a comparison of e1 with a
// threshold, decided from the invariants of A^T A (internal/rotation_kernel.h); RD is computed
// only for epsilon_rd = +infinity. A reflection costs RD >= sqrt(3).
[[nodiscard]] RotationTest test_rotation_distortion(const RotationMoments& moments,
                                                    const Eigen::Vector3d& candidate_p,
                                                    const Eigen::Vector3d& candidate_q,
                                                    double epsilon_rd,
                                                    double degenerate_tolerance = 1e-6);

// One T4 test of a batch: a candidate pair against the moments of a set (each request may
// name different moments, so one batch can serve the candidates of many tree nodes).
// All three pointers must be non-null (test_rotation_batch throws otherwise).
struct RotationRequest {
  const RotationMoments* moments = nullptr;
  const double* candidate_p = nullptr;  // embedded position (x, y, z) in P
  const double* candidate_q = nullptr;  // the same in Q
};

// The widest T4 vector this CPU runs: 8 (AVX-512), 4 (AVX2), 2 (SSE2) or 1.
[[nodiscard]] int widest_rotation_lanes();

// test_rotation_distortion's verdict for every request, `lanes` candidates per vector
// (0 = 4 where the CPU has AVX2, else 2; 1, 2, 4 or 8, wider than the CPU runs is narrowed): 4 or
// 8 at a time branch-free, the rest in pairs sharing moments or alone. Every width
// performs the same IEEE operations per candidate, so verdicts are identical at any width.
// With epsilon_rd = +infinity (exact RD) candidates go one at a time.
void test_rotation_batch(std::span<const RotationRequest> requests, double epsilon_rd,
                         double degenerate_tolerance, std::span<RotationVerdict> verdicts,
                         int lanes = 0);

}  // namespace evbatch
