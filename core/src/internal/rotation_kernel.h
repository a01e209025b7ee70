#pragma once
// T4's arithmetic (paper §4.2, rotation distortion), split so that the search can test two
// candidates at once: rotation_invariants<V> forms, per candidate, the invariants of the two
// fitted maps A_pq and A_qp; decide_direction turns one map's invariants into the verdict.
// V is double or a two-lane GCC vector of doubles: the template performs exactly the same
// IEEE operations in the same order for each lane, so both give bit-identical verdicts (the
// core is compiled with -ffp-contract=off, so no lane or scalar gets a fused multiply-add).

#include <algorithm>
#include <cmath>
#include <limits>

#include "evbatch/core/pruning_tests.h"

namespace evbatch::internal {

#if defined(__GNUC__)
using Double2 = double __attribute__((vector_size(16)));
#define EVBATCH_HAVE_DOUBLE2 1
#endif

template <class V>
inline V broadcast(double x) {
  return V{} + x;  // scalar-vector arithmetic broadcasts; for double it is x
}

inline constexpr double kSqrt3 = 1.7320508075688772;

// Invariants of a 3x3 map A: tr = ||A||_F^2, i2 = ||cof A||_F^2 (the squared 2x2 minors,
// = the second invariant of A^T A by Cauchy-Binet), det = det A.
template <class V>
struct MapInvariants {
  V tr, i2, det;
};

// Row-major 3x3 a.
template <class V>
inline MapInvariants<V> map_invariants(const V a[9]) {
  const V c0 = a[4] * a[8] - a[5] * a[7], c1 = a[5] * a[6] - a[3] * a[8],
          c2 = a[3] * a[7] - a[4] * a[6], c3 = a[2] * a[7] - a[1] * a[8],
          c4 = a[0] * a[8] - a[2] * a[6], c5 = a[1] * a[6] - a[0] * a[7],
          c6 = a[1] * a[5] - a[2] * a[4], c7 = a[2] * a[3] - a[0] * a[5],
          c8 = a[0] * a[4] - a[1] * a[3];
  MapInvariants<V> out;
  out.tr = a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3] + a[4] * a[4] + a[5] * a[5] +
           a[6] * a[6] + a[7] * a[7] + a[8] * a[8];
  out.i2 = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3 + c4 * c4 + c5 * c5 + c6 * c6 + c7 * c7 +
           c8 * c8;
  out.det = a[0] * c0 + a[1] * c1 + a[2] * c2;
  return out;
}

// Everything T4 needs about one candidate.
template <class V>
struct RotationInvariants {
  V trace_p, det_p;  // of G_p = sum x x^T (degeneracy)
  V trace_q, det_q;  // of G_q = sum y y^T
  MapInvariants<V> forward;   // A_pq = K G_p^-1, K = sum y x^T
  MapInvariants<V> backward;  // A_qp = K^T G_q^-1
};

// Adjugate (packed xx xy xz yy yz zz) and determinant of a symmetric 3x3 matrix.
template <class V>
inline V symmetric_adjugate(const V g[6], V adj[6]) {
  adj[0] = g[3] * g[5] - g[4] * g[4];
  adj[1] = g[2] * g[4] - g[1] * g[5];
  adj[2] = g[1] * g[4] - g[2] * g[3];
  adj[3] = g[0] * g[5] - g[2] * g[2];
  adj[4] = g[1] * g[2] - g[0] * g[4];
  adj[5] = g[0] * g[3] - g[1] * g[1];
  return g[0] * adj[0] + g[1] * adj[1] + g[2] * adj[2];
}

// cp, cq: the candidate's embedded positions (x, y, z), one lane per candidate. With
// u = c_p - mean_p and v = c_q - mean_q: sum (p_i - c_p)(p_i - c_p)^T = S_pp + n u u^T, and
// likewise for the q side and the cross term K = sum (q_i - c_q)(p_i - c_p)^T.
template <class V>
inline RotationInvariants<V> rotation_invariants(const RotationMoments& m, const V cp[3],
                                                 const V cq[3]) {
  const double n = m.count;
  const V u[3] = {cp[0] - m.mean_p[0], cp[1] - m.mean_p[1], cp[2] - m.mean_p[2]};
  const V v[3] = {cq[0] - m.mean_q[0], cq[1] - m.mean_q[1], cq[2] - m.mean_q[2]};
  constexpr int kRow[6] = {0, 0, 0, 1, 1, 2};
  constexpr int kCol[6] = {0, 1, 2, 1, 2, 2};
  V gram_p[6], gram_q[6], cross[9];
  for (int k = 0; k < 6; ++k) {
    gram_p[k] = m.scatter_pp[k] + n * u[kRow[k]] * u[kCol[k]];
    gram_q[k] = m.scatter_qq[k] + n * v[kRow[k]] * v[kCol[k]];
  }
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) cross[3 * r + c] = m.scatter_qp[3 * r + c] + n * v[r] * u[c];
  }
  V adj_p[6], adj_q[6];
  RotationInvariants<V> out;
  out.det_p = symmetric_adjugate(gram_p, adj_p);
  out.det_q = symmetric_adjugate(gram_q, adj_q);
  out.trace_p = gram_p[0] + gram_p[3] + gram_p[5];
  out.trace_q = gram_q[0] + gram_q[3] + gram_q[5];
  constexpr int kPacked[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};
  const V inverse_p = broadcast<V>(1.0) / out.det_p;
  const V inverse_q = broadcast<V>(1.0) / out.det_q;
  V a[9], b[9];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      a[3 * r + c] = (cross[3 * r] * adj_p[kPacked[0][c]] + cross[3 * r + 1] * adj_p[kPacked[1][c]] +
                      cross[3 * r + 2] * adj_p[kPacked[2][c]]) *
                     inverse_p;
      b[3 * r + c] = (cross[r] * adj_q[kPacked[0][c]] + cross[3 + r] * adj_q[kPacked[1][c]] +
                      cross[6 + r] * adj_q[kPacked[2][c]]) *
                     inverse_q;
    }
  }
  out.forward = map_invariants(a);
  out.backward = map_invariants(b);
  return out;
}

// Nearly coplanar vectors: det(G) <= tolerance^2 (tr G / 3)^3.
inline bool is_degenerate(double trace, double det, double tolerance) {
  const double third = trace / 3.0;
  return !(third > 0.0) || !(det > tolerance * tolerance * third * third * third);
}

struct DirectionResult {
  bool pass = false;
  double distortion = 0.0;  // exact when asked for, else a lower bound
};

// RD = ||A - s R||_F, R the polar rotation of A, s = sign det A; decides RD <= epsilon without
// computing RD. With sigma_i the singular values, e1 = sum sigma, e2 = sum sigma_i sigma_j,
// e3 = prod sigma: RD^2 = tr - 2 s e1 + 3 where tr = e1^2 - 2 e2, and e2^2 = I2 + 2 e1 e3.
// So e1 is the fixed point of F(e) = sqrt(tr + 2 sqrt(I2 + 2 e3 e)), where
// F' = e3 / (F sqrt(I2 + 2 e3 e)) <= e3 / sqrt(tr I2) <= 1/3 (AM-GM) on e >= 0: F(e) - e is
// strictly decreasing, hence t <= e1 exactly when F(t) >= t, i.e. when t^2 <= tr or
// 4 (I2 + 2 e3 t) >= (t^2 - tr)^2. RD <= epsilon is such a comparison of e1 with a threshold
// t: polynomial arithmetic, no square root, no eigen-decomposition. `exact` also computes RD,
// iterating F from both sides (a digit per step).
inline DirectionResult decide_direction(double tr, double i2, double det, double epsilon,
                                        bool exact) {
  if (!exact) {
    // A reflection costs sum (sigma + 1)^2 >= 3, and RD = ||A - s R|| >= | ||A|| - sqrt(3) |.
    if (det < 0.0 && epsilon < kSqrt3) return {false, kSqrt3};
    const double above = kSqrt3 + epsilon;
    const double below = kSqrt3 - epsilon;
    if (tr > above * above || (below > 0.0 && tr < below * below)) {
      return {false, std::abs(std::sqrt(tr) - kSqrt3)};
    }
  }
  const double e3 = std::abs(det);
  const double sign = det < 0.0 ? -1.0 : 1.0;
  if (!exact) {
    const double epsilon2 = epsilon * epsilon;
    bool pass = false;
    if (sign > 0.0) {  // pass iff e1 >= t = (tr + 3 - eps^2) / 2, i.e. F(t) >= t
      const double t = 0.5 * (tr + 3.0 - epsilon2);
      const double excess = t * t - tr;
      pass = t <= 0.0 || excess <= 0.0 || 4.0 * (i2 + 2.0 * e3 * t) >= excess * excess;
    } else {  // pass iff e1 <= t = (eps^2 - tr - 3) / 2, i.e. not F(t) > t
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

// The verdict from one lane's invariants.
inline RotationTest decide_rotation(double trace_p, double det_p, double trace_q, double det_q,
                                    const MapInvariants<double>& forward,
                                    const MapInvariants<double>& backward, double epsilon_rd,
                                    double degenerate_tolerance) {
  RotationTest result;
  if (is_degenerate(trace_p, det_p, degenerate_tolerance) ||
      is_degenerate(trace_q, det_q, degenerate_tolerance)) {
    result.verdict = RotationVerdict::kDegenerate;
    result.distortion = std::numeric_limits<double>::infinity();
    return result;
  }
  const bool exact = !(epsilon_rd < std::numeric_limits<double>::infinity());
  const DirectionResult f = decide_direction(forward.tr, forward.i2, forward.det, epsilon_rd, exact);
  result.distortion = f.distortion;
  if (!f.pass) {
    result.verdict = RotationVerdict::kDistorted;
    return result;
  }
  const DirectionResult b =
      decide_direction(backward.tr, backward.i2, backward.det, epsilon_rd, exact);
  result.distortion = std::max(f.distortion, b.distortion);
  result.verdict = b.pass ? RotationVerdict::kPass : RotationVerdict::kDistorted;
  return result;
}

#if defined(EVBATCH_HAVE_DOUBLE2)
// Two candidates against the same moments, one per lane; bit-identical to two scalar calls.
inline void test_rotation_distortion_pair(const RotationMoments& m, const double* cp0,
                                          const double* cq0, const double* cp1,
                                          const double* cq1, double epsilon_rd,
                                          double degenerate_tolerance, RotationTest out[2]) {
  const Double2 cp[3] = {{cp0[0], cp1[0]}, {cp0[1], cp1[1]}, {cp0[2], cp1[2]}};
  const Double2 cq[3] = {{cq0[0], cq1[0]}, {cq0[1], cq1[1]}, {cq0[2], cq1[2]}};
  const RotationInvariants<Double2> lanes = rotation_invariants<Double2>(m, cp, cq);
  for (int lane = 0; lane < 2; ++lane) {
    out[lane] = decide_rotation(
        lanes.trace_p[lane], lanes.det_p[lane], lanes.trace_q[lane], lanes.det_q[lane],
        {lanes.forward.tr[lane], lanes.forward.i2[lane], lanes.forward.det[lane]},
        {lanes.backward.tr[lane], lanes.backward.i2[lane], lanes.backward.det[lane]},
        epsilon_rd, degenerate_tolerance);
  }
}
#endif

}  // namespace evbatch::internal
