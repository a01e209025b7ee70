#pragma once
// T4's arithmetic (paper §4.2, rotation distortion), split so that the search can test many
// candidates at once: RotationKernel<V> forms, per candidate, the invariants of the two
// fitted maps A_pq and A_qp; decide_direction (one lane) or decide_lanes (all lanes) turns one
// map's invariants into the verdict. V is double or a GCC vector of 2, 4 or 8 doubles: the
// templates perform exactly the same IEEE operations in the same order for each lane, so every
// width gives bit-identical verdicts (the core is compiled with -ffp-contract=off, so no lane or
// scalar gets a fused multiply-add; +, -, *, / are correctly rounded at every width).

#include <algorithm>
#include <cmath>
#include <limits>
#include <type_traits>
#include <utility>

#include "evbatch/core/pruning_tests.h"

namespace evbatch::internal {

#if defined(__GNUC__)
using Double2 = double __attribute__((vector_size(16)));
using Double4 = double __attribute__((vector_size(32)));
using Double8 = double __attribute__((vector_size(64)));
#define EVBATCH_HAVE_VECTOR_DOUBLES 1
// The batch kernels are instantiated inside entry points compiled for AVX2 / AVX-512
// (pruning_tests.cpp, target + flatten attributes). Forcing every helper inline keeps each ISA's
// code inside its own entry point: no out-of-line copy compiled for one ISA can be picked by the
// linker for another, and no vector is passed between functions compiled for different ISAs
// (whose calling conventions for 256/512-bit vectors differ).
#define EVBATCH_KERNEL_INLINE inline __attribute__((always_inline))
#else
#define EVBATCH_KERNEL_INLINE inline
#endif

template <class V>
EVBATCH_KERNEL_INLINE V broadcast(double x) {
  return x - V{};  // scalar-vector arithmetic broadcasts; x - (+0) keeps -0 (x + 0 would not)
}

inline constexpr double kSqrt3 = 1.7320508075688772;

// Packed symmetric 3x3 storage (xx xy xz yy yz zz): row and column of each entry, and the entry
// of each (row, column).
inline constexpr int kPackedRow[6] = {0, 0, 0, 1, 1, 2};
inline constexpr int kPackedCol[6] = {0, 1, 2, 1, 2, 2};
inline constexpr int kPackedIndex[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

// Invariants of a 3x3 map A: tr = ||A||_F^2, i2 = ||cof A||_F^2 (the squared 2x2 minors,
// = the second invariant of A^T A by Cauchy-Binet), det = det A.
template <class V>
struct MapInvariants {
  V tr, i2, det;
};

// Row-major 3x3 a.
template <class V>
EVBATCH_KERNEL_INLINE MapInvariants<V> map_invariants(const V a[9]) {
  const V c0 = a[4] * a[8] - a[5] * a[7], c1 = a[5] * a[6] - a[3] * a[8],
          c2 = a[3] * a[7] - a[4] * a[6], c3 = a[2] * a[7] - a[1] * a[8],
          c4 = a[0] * a[8] - a[2] * a[6], c5 = a[1] * a[6] - a[0] * a[7],
          c6 = a[1] * a[5] - a[2] * a[4], c7 = a[2] * a[3] - a[0] * a[5],
          c8 = a[0] * a[4] - a[1] * a[3];
  MapInvariants<V> out;
  out.tr = a[0] * a[0] + a[1] * a[1] + a[2] * a[2] + a[3] * a[3] + a[4] * a[4] + a[5] * a[5] +
           a[6] * a[6] + a[7] * a[7] + a[8] * a[8];
  out.i2 = c0 * c0 + c1 * c1 + c2 * c2 + c3 * c3 + c4 * c4 + c5 * c5 + c6 * c6 + c7 * c7 + c8 * c8;
  out.det = a[0] * c0 + a[1] * c1 + a[2] * c2;
  return out;
}

// Everything T4 needs about one candidate.
template <class V>
struct RotationInvariants {
  V trace_p, det_p;           // of G_p = sum x x^T (degeneracy)
  V trace_q, det_q;           // of G_q = sum y y^T
  MapInvariants<V> forward;   // A_pq = K G_p^-1, K = sum y x^T
  MapInvariants<V> backward;  // A_qp = K^T G_q^-1
};

// Adjugate (packed xx xy xz yy yz zz) and determinant of a symmetric 3x3 matrix.
template <class V>
EVBATCH_KERNEL_INLINE V symmetric_adjugate(const V g[6], V adj[6]) {
  adj[0] = g[3] * g[5] - g[4] * g[4];
  adj[1] = g[2] * g[4] - g[1] * g[5];
  adj[2] = g[1] * g[4] - g[2] * g[3];
  adj[3] = g[0] * g[5] - g[2] * g[2];
  adj[4] = g[1] * g[2] - g[0] * g[4];
  adj[5] = g[0] * g[3] - g[1] * g[1];
  return g[0] * adj[0] + g[1] * adj[1] + g[2] * adj[2];
}

// RotationMoments with one lane per candidate (each lane may belong to a different set).
template <class V>
struct LaneMoments {
  V count;
  V mean_p[3], mean_q[3];
  V scatter_pp[6], scatter_qq[6], scatter_qp[9];
};

// The same moments in every lane (V = double: a plain copy).
template <class V>
EVBATCH_KERNEL_INLINE LaneMoments<V> broadcast_moments(const RotationMoments& x) {
  LaneMoments<V> m;
  m.count = broadcast<V>(x.count);
  for (int i = 0; i < 3; ++i) m.mean_p[i] = broadcast<V>(x.mean_p[i]);
  for (int i = 0; i < 3; ++i) m.mean_q[i] = broadcast<V>(x.mean_q[i]);
  for (int i = 0; i < 6; ++i) m.scatter_pp[i] = broadcast<V>(x.scatter_pp[i]);
  for (int i = 0; i < 6; ++i) m.scatter_qq[i] = broadcast<V>(x.scatter_qq[i]);
  for (int i = 0; i < 9; ++i) m.scatter_qp[i] = broadcast<V>(x.scatter_qp[i]);
  return m;
}

// T4's work for one candidate: the constructor forms G_p, G_q and K; forward() adds A_pq's
// invariants, backward() A_qp's (needed only where A_pq passed).
// cp, cq: the candidate's embedded positions (x, y, z), one lane per candidate. With
// u = c_p - mean_p and v = c_q - mean_q: sum (p_i - c_p)(p_i - c_p)^T = S_pp + n u u^T, and
// likewise for the q side and the cross term K = sum (q_i - c_q)(p_i - c_p)^T.
template <class V>
class RotationKernel {
 public:
  EVBATCH_KERNEL_INLINE RotationKernel(const LaneMoments<V>& m, const V cp[3], const V cq[3]) {
    const V n = m.count;
    const V u[3] = {cp[0] - m.mean_p[0], cp[1] - m.mean_p[1], cp[2] - m.mean_p[2]};
    const V v[3] = {cq[0] - m.mean_q[0], cq[1] - m.mean_q[1], cq[2] - m.mean_q[2]};
    V gram_p[6], gram_q[6];
    for (int k = 0; k < 6; ++k) {
      gram_p[k] = m.scatter_pp[k] + n * u[kPackedRow[k]] * u[kPackedCol[k]];
      gram_q[k] = m.scatter_qq[k] + n * v[kPackedRow[k]] * v[kPackedCol[k]];
    }
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) cross_[3 * r + c] = m.scatter_qp[3 * r + c] + n * v[r] * u[c];
    }
    out_.det_p = symmetric_adjugate(gram_p, adj_p_);
    out_.det_q = symmetric_adjugate(gram_q, adj_q_);
    out_.trace_p = gram_p[0] + gram_p[3] + gram_p[5];
    out_.trace_q = gram_q[0] + gram_q[3] + gram_q[5];
  }

  // A_pq = K G_p^-1 (maps the p vectors onto the q vectors).
  EVBATCH_KERNEL_INLINE void forward() {
    out_.forward = fitted_map(adj_p_, out_.det_p, /*transposed=*/false);
  }

  // A_qp = K^T G_q^-1.
  EVBATCH_KERNEL_INLINE void backward() {
    out_.backward = fitted_map(adj_q_, out_.det_q, /*transposed=*/true);
  }

  const RotationInvariants<V>& invariants() const { return out_; }

  // det K: with G_p, G_q positive definite, det A_pq = det K / det G_p and det A_qp =
  // det K / det G_q share its sign, so a reflection is known before either map is formed.
  EVBATCH_KERNEL_INLINE V cross_determinant() const {
    const V* k = cross_;
    return k[0] * (k[4] * k[8] - k[5] * k[7]) + k[1] * (k[5] * k[6] - k[3] * k[8]) +
           k[2] * (k[3] * k[7] - k[4] * k[6]);
  }

 private:
  // Invariants of (K or K^T) G^-1 with G's adjugate and determinant.
  EVBATCH_KERNEL_INLINE MapInvariants<V> fitted_map(const V adj[6], V det, bool transposed) const {
    const auto k = [&](int r, int j) __attribute__((always_inline)) {
      return transposed ? cross_[3 * j + r] : cross_[3 * r + j];
    };
    const V inverse = broadcast<V>(1.0) / det;
    V a[9];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) {
        a[3 * r + c] = (k(r, 0) * adj[kPackedIndex[0][c]] + k(r, 1) * adj[kPackedIndex[1][c]] +
                        k(r, 2) * adj[kPackedIndex[2][c]]) *
                       inverse;
      }
    }
    return map_invariants(a);
  }

  V cross_[9];
  V adj_p_[6], adj_q_[6];
  RotationInvariants<V> out_;
};

// The T4 widths ElectorsSearchOptions::t4_lanes and test_rotation_batch accept (0 = default).
inline bool is_rotation_lane_count(int lanes) {
  return lanes == 0 || lanes == 1 || lanes == 2 || lanes == 4 || lanes == 8;
}

// T4 for `count` requests into `verdicts` (test_rotation_batch without the checks).
using RotationBatchFunction = void (*)(const RotationRequest* requests, int count,
                                       double epsilon_rd, double degenerate_tolerance,
                                       RotationVerdict* verdicts);

// The batch kernel for `lanes` (0, 1, 2, 4 or 8; see ElectorsSearchOptions::t4_lanes) on this
// CPU; one at a time where epsilon_rd is +infinity (RD itself is computed).
RotationBatchFunction rotation_batch_function(int lanes, double epsilon_rd);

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

// The verdict's steps for one lane: degeneracy, then A_pq (reject or go on), then A_qp.
inline bool degenerate_rotation(double trace_p, double det_p, double trace_q, double det_q,
                                double degenerate_tolerance) {
  return is_degenerate(trace_p, det_p, degenerate_tolerance) ||
         is_degenerate(trace_q, det_q, degenerate_tolerance);
}

inline RotationTest degenerate_verdict() {
  return {RotationVerdict::kDegenerate, std::numeric_limits<double>::infinity()};
}

inline bool is_exact(double epsilon_rd) {
  return !(epsilon_rd < std::numeric_limits<double>::infinity());
}

// One candidate, one at a time.
inline RotationTest test_rotation(const RotationMoments& m, const double* cp, const double* cq,
                                  double epsilon_rd, double degenerate_tolerance) {
  RotationKernel<double> kernel(broadcast_moments<double>(m), cp, cq);
  const RotationInvariants<double>& x = kernel.invariants();
  if (degenerate_rotation(x.trace_p, x.det_p, x.trace_q, x.det_q, degenerate_tolerance)) {
    return degenerate_verdict();
  }
  const bool exact = is_exact(epsilon_rd);
  if (!exact && epsilon_rd < kSqrt3 && kernel.cross_determinant() < 0.0) {
    return {RotationVerdict::kDistorted, kSqrt3};  // a reflection: sum (sigma + 1)^2 >= 3
  }
  kernel.forward();
  const DirectionResult f =
      decide_direction(x.forward.tr, x.forward.i2, x.forward.det, epsilon_rd, exact);
  if (!f.pass) return {RotationVerdict::kDistorted, f.distortion};
  kernel.backward();
  const DirectionResult b =
      decide_direction(x.backward.tr, x.backward.i2, x.backward.det, epsilon_rd, exact);
  return {b.pass ? RotationVerdict::kPass : RotationVerdict::kDistorted,
          std::max(f.distortion, b.distortion)};
}

// One request alone (test_rotation, with its early exits).
EVBATCH_KERNEL_INLINE void test_rotation_one(const RotationRequest& r, double epsilon_rd,
                                             double degenerate_tolerance,
                                             RotationVerdict* verdict) {
  *verdict =
      test_rotation(*r.moments, r.candidate_p, r.candidate_q, epsilon_rd, degenerate_tolerance)
          .verdict;
}

#if defined(EVBATCH_HAVE_VECTOR_DOUBLES)
// ---- Many candidates per vector (test_rotation_batch): branch-free versions of the verdict's
// steps, lane for lane the same IEEE operations as the scalar code above.

template <class V>
using LaneMask = decltype(V{} < V{});  // -1 (true) or 0 per lane

// |x| by clearing the sign bit, as std::abs does.
template <class V>
EVBATCH_KERNEL_INLINE V lane_abs(V x) {
  using M = LaneMask<V>;
  using Element = std::remove_reference_t<decltype(M{}[0])>;
  return reinterpret_cast<V>(reinterpret_cast<M>(x) & (M{} + std::numeric_limits<Element>::max()));
}

// is_degenerate per lane.
template <class V>
EVBATCH_KERNEL_INLINE LaneMask<V> degenerate_lanes(V trace, V det, double tolerance) {
  const V third = trace / 3.0;
  return ~(third > 0.0) | ~(det > tolerance * tolerance * third * third * third);
}

// decide_direction's verdict (not exact) per lane.
template <class V>
EVBATCH_KERNEL_INLINE LaneMask<V> decide_lanes(const MapInvariants<V>& x, double epsilon) {
  using M = LaneMask<V>;
  const M negative = x.det < 0.0;
  M fail = epsilon < kSqrt3 ? negative : M{};
  const double above = kSqrt3 + epsilon;
  const double below = kSqrt3 - epsilon;
  fail |= x.tr > above * above;
  if (below > 0.0) fail |= x.tr < below * below;
  const V e3 = lane_abs(x.det);
  const double epsilon2 = epsilon * epsilon;
  const V t = 0.5 * (x.tr + 3.0 - epsilon2);  // det >= 0: pass iff F(t) >= t
  const V excess = t * t - x.tr;
  const M pass_positive =
      (t <= 0.0) | (excess <= 0.0) | (4.0 * (x.i2 + 2.0 * e3 * t) >= excess * excess);
  const V tn = 0.5 * (epsilon2 - x.tr - 3.0);  // det < 0: pass iff not F(tn) > tn
  const V excess_n = tn * tn - x.tr;
  const M pass_negative =
      ~((tn < 0.0) | (excess_n < 0.0) | (4.0 * (x.i2 + 2.0 * e3 * tn) > excess_n * excess_n));
  return ~fail & ((negative & pass_negative) | (~negative & pass_positive));
}

// {value(0), ..., value(W - 1)} built in registers (a vector initialiser: no scalar stores
// followed by a wide load, which would stall store forwarding).
template <class V, int W, class Value, std::size_t... Lane>
EVBATCH_KERNEL_INLINE V gather_lanes(const Value& value, std::index_sequence<Lane...>) {
  return V{value(static_cast<int>(Lane))...};
}

template <class V, int W, class Value>
EVBATCH_KERNEL_INLINE V gather_lanes(const Value& value) {
  return gather_lanes<V, W>(value, std::make_index_sequence<W>{});
}

// One vector of W requests (not exact: epsilon_rd finite). Lanes are independent: a
// degenerate lane's maps hold garbage that its verdict never reads.
template <class V, int W>
EVBATCH_KERNEL_INLINE void test_rotation_lanes(const RotationRequest* requests, double epsilon_rd,
                                               double degenerate_tolerance,
                                               RotationVerdict* verdicts) {
  LaneMoments<V> m;
  const RotationMoments& first = *requests[0].moments;
  bool shared = true;  // the common case: one tree node's candidates
  for (int lane = 1; lane < W; ++lane) shared = shared && requests[lane].moments == &first;
  if (shared) {
    m = broadcast_moments<V>(first);
  } else {
    const auto field = [&](auto member) __attribute__((always_inline)) {
      return gather_lanes<V, W>([&](int lane) { return member(*requests[lane].moments); });
    };
    m.count = field([](const RotationMoments& x) { return double(x.count); });
    for (int i = 0; i < 3; ++i) {
      m.mean_p[i] = field([i](const RotationMoments& x) { return x.mean_p[i]; });
      m.mean_q[i] = field([i](const RotationMoments& x) { return x.mean_q[i]; });
    }
    for (int i = 0; i < 6; ++i) {
      m.scatter_pp[i] = field([i](const RotationMoments& x) { return x.scatter_pp[i]; });
      m.scatter_qq[i] = field([i](const RotationMoments& x) { return x.scatter_qq[i]; });
    }
    for (int i = 0; i < 9; ++i) {
      m.scatter_qp[i] = field([i](const RotationMoments& x) { return x.scatter_qp[i]; });
    }
  }
  V cp[3], cq[3];
  for (int i = 0; i < 3; ++i) {
    cp[i] = gather_lanes<V, W>([&](int lane) { return requests[lane].candidate_p[i]; });
    cq[i] = gather_lanes<V, W>([&](int lane) { return requests[lane].candidate_q[i]; });
  }
  RotationKernel<V> kernel(m, cp, cq);
  const RotationInvariants<V>& x = kernel.invariants();
  using M = LaneMask<V>;
  const M degenerate = degenerate_lanes(x.trace_p, x.det_p, degenerate_tolerance) |
                       degenerate_lanes(x.trace_q, x.det_q, degenerate_tolerance);
  // A reflection (det K < 0) fails as in test_rotation: sum (sigma + 1)^2 >= 3.
  const M reflection = epsilon_rd < kSqrt3 ? (kernel.cross_determinant() < 0.0) : M{};
  M pass = ~(degenerate | reflection);
  // Whole-vector early exits (the verdict per lane is the same with or without them).
  const auto any = [](M mask) __attribute__((always_inline)) {
    for (int lane = 0; lane < W; ++lane) {
      if (mask[lane] != 0) return true;
    }
    return false;
  };
  if (any(pass)) {
    kernel.forward();
    pass &= decide_lanes(x.forward, epsilon_rd);
    if (any(pass)) {
      kernel.backward();
      pass &= decide_lanes(x.backward, epsilon_rd);
    }
  }
  for (int lane = 0; lane < W; ++lane) {
    verdicts[lane] = degenerate[lane] != 0 ? RotationVerdict::kDegenerate
                     : pass[lane] != 0     ? RotationVerdict::kPass
                                           : RotationVerdict::kDistorted;
  }
}

// Two candidates against the same moments, one per lane; bit-identical to two scalar calls
// (A_qp is formed only when a lane still needs it).
EVBATCH_KERNEL_INLINE void test_rotation_pair(const RotationMoments& m, const double* cp0,
                                              const double* cq0, const double* cp1,
                                              const double* cq1, double epsilon_rd,
                                              double degenerate_tolerance, RotationTest out[2]) {
  const Double2 cp[3] = {{cp0[0], cp1[0]}, {cp0[1], cp1[1]}, {cp0[2], cp1[2]}};
  const Double2 cq[3] = {{cq0[0], cq1[0]}, {cq0[1], cq1[1]}, {cq0[2], cq1[2]}};
  RotationKernel<Double2> kernel(broadcast_moments<Double2>(m), cp, cq);
  const RotationInvariants<Double2>& x = kernel.invariants();
  const bool exact = is_exact(epsilon_rd);
  const bool reflections_fail = !exact && epsilon_rd < kSqrt3;
  const Double2 cross_det = kernel.cross_determinant();
  bool open[2] = {false, false};
  for (int lane = 0; lane < 2; ++lane) {
    if (degenerate_rotation(x.trace_p[lane], x.det_p[lane], x.trace_q[lane], x.det_q[lane],
                            degenerate_tolerance)) {
      out[lane] = degenerate_verdict();
    } else if (reflections_fail && cross_det[lane] < 0.0) {
      out[lane] = {RotationVerdict::kDistorted, kSqrt3};  // a reflection, as in test_rotation
    } else {
      open[lane] = true;
    }
  }
  if (!open[0] && !open[1]) return;
  kernel.forward();
  DirectionResult f[2];
  for (int lane = 0; lane < 2; ++lane) {
    if (!open[lane]) continue;
    open[lane] = false;
    f[lane] = decide_direction(x.forward.tr[lane], x.forward.i2[lane], x.forward.det[lane],
                               epsilon_rd, exact);
    if (!f[lane].pass) {
      out[lane] = {RotationVerdict::kDistorted, f[lane].distortion};
      continue;
    }
    open[lane] = true;
  }
  if (!open[0] && !open[1]) return;
  kernel.backward();
  for (int lane = 0; lane < 2; ++lane) {
    if (!open[lane]) continue;
    const DirectionResult b = decide_direction(x.backward.tr[lane], x.backward.i2[lane],
                                               x.backward.det[lane], epsilon_rd, exact);
    out[lane] = {b.pass ? RotationVerdict::kPass : RotationVerdict::kDistorted,
                 std::max(f[lane].distortion, b.distortion)};
  }
}

// All requests: W at a time (W = 4 or 8, branch-free; W - 1 left over also go as one padded
// vector), then pairs that share moments (two lanes with test_rotation's early exits: cheaper
// for the one or two candidates many tree nodes have), then one at a time. W = 2: pairs only.
template <class V, int W>
EVBATCH_KERNEL_INLINE void test_rotation_all_lanes(const RotationRequest* requests, int count,
                                                   double epsilon_rd, double degenerate_tolerance,
                                                   RotationVerdict* verdicts) {
  int done = 0;
  if constexpr (W > 2) {
    for (; done + W <= count; done += W) {
      test_rotation_lanes<V, W>(requests + done, epsilon_rd, degenerate_tolerance, verdicts + done);
    }
    // W - 1 left: one padded vector is cheaper than a pair and a single.
    if (count - done == W - 1) {
      RotationRequest padded[W];
      RotationVerdict padded_verdicts[W];
      for (int lane = 0; lane < W; ++lane)
        padded[lane] = requests[std::min(done + lane, count - 1)];
      test_rotation_lanes<V, W>(padded, epsilon_rd, degenerate_tolerance, padded_verdicts);
      for (int lane = 0; lane < W - 1; ++lane) verdicts[done + lane] = padded_verdicts[lane];
      return;
    }
  }
  while (done < count) {
    const RotationRequest& a = requests[done];
    if (done + 1 < count && requests[done + 1].moments == a.moments) {
      const RotationRequest& b = requests[done + 1];
      RotationTest out[2];
      test_rotation_pair(*a.moments, a.candidate_p, a.candidate_q, b.candidate_p, b.candidate_q,
                         epsilon_rd, degenerate_tolerance, out);
      verdicts[done] = out[0].verdict;
      verdicts[done + 1] = out[1].verdict;
      done += 2;
    } else {
      test_rotation_one(a, epsilon_rd, degenerate_tolerance, verdicts + done);
      ++done;
    }
  }
}
#endif

}  // namespace evbatch::internal
