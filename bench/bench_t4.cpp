// T4 (rotation distortion, §4.2) in isolation: the test that dominates the search's time.
// t4/exact calls the core's rotation_distortion as the search does; t4/bounded is a PROTOTYPE
// of a cheaper decision for d = 3 (not used by the core; docs/performance.md): it decides
// "RD <= eps_RD?" from rigorous bounds and falls back to the exact value only when they do not
// settle it. The decision_mismatches counter checks both agree on every sampled configuration.

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>

#include "bench_registry.h"
#include "evbatch/core/electors_search.h"
#include "evbatch/core/pruning_tests.h"
#include "synthetic_pairs.h"

namespace evbatch::bench {
namespace {

struct T4Sample {
  std::vector<FeaturePair> set;  // the d = 3 earlier pairs
  FeaturePair candidate;
};

struct T4Workload {
  FeatureGraphPair graphs;
  std::vector<T4Sample> samples;
};

// Rigorous-bound decision of max(RD_pq, RD_qp) <= eps for d = 3, or -1 when undecided.
// With A = To From^-1 (exact for d = 3), A_qp = A^-1, so sigma(A_qp) = 1 / sigma(A).
// RD^2 = sum (sigma_i - s)^2, s = sign det A. Reflection (s = -1): RD >= sqrt(3).
// Otherwise RD^2 = e1 - 2 t + 3 with e1 = |A|_F^2 and t = sum sigma_i, bounded by
// |A|_F <= t <= sqrt(3) |A|_F.
int bounded_decision(const Eigen::Matrix3d& from, const Eigen::Matrix3d& to, double eps,
                     double tolerance) {
  const double det_from = from.determinant(), det_to = to.determinant();
  // Degenerate (either side nearly coplanar) needs the exact eigenvalues: undecided.
  const double tol2 = tolerance * tolerance;
  const double tr_from = from.squaredNorm(), tr_to = to.squaredNorm();
  // lambda_min(G) >= det(G) / trace(G)^2 with det(G) = det^2: clearly non-degenerate when
  // det^2 > 10 tol^2 trace^3 (factor 10: margin for rounding).
  if (!(det_from * det_from > 10 * tol2 * tr_from * tr_from * tr_from) ||
      !(det_to * det_to > 10 * tol2 * tr_to * tr_to * tr_to)) {
    return -1;
  }
  const double margin = 1e-9;
  if ((det_from < 0) != (det_to < 0)) return eps < std::sqrt(3.0) * (1 - margin) ? 0 : -1;
  const Eigen::Matrix3d a = to * from.inverse();
  const Eigen::Matrix3d b = from * to.inverse();
  for (const Eigen::Matrix3d* m : {&a, &b}) {
    const double norm = m->norm();
    if (std::abs(norm - std::sqrt(3.0)) > eps * (1 + margin)) return 0;  // lower bound
  }
  return -1;  // would need the nuclear norm; the exact path decides
}

void t4_exact(benchmark::State& state, const std::shared_ptr<const T4Workload>& w) {
  const double eps = ElectorsSearchOptions{}.epsilon_rd;
  std::int64_t accepted = 0;
  for (auto _ : state) {
    accepted = 0;
    for (const T4Sample& s : w->samples) {
      accepted += rotation_distortion(w->graphs.p, w->graphs.q, s.set, s.candidate, 3) <= eps;
    }
    benchmark::DoNotOptimize(accepted);
  }
  state.counters["samples"] = static_cast<double>(w->samples.size());
  state.counters["accepted"] = static_cast<double>(accepted);
  state.counters["ns_per_test"] = benchmark::Counter(
      static_cast<double>(w->samples.size()) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

void t4_bounded(benchmark::State& state, const std::shared_ptr<const T4Workload>& w) {
  const double eps = ElectorsSearchOptions{}.epsilon_rd;
  std::int64_t accepted = 0, undecided = 0, mismatches = 0;
  for (const T4Sample& s : w->samples) {  // correctness, untimed
    Eigen::Matrix3d from, to;
    for (int i = 0; i < 3; ++i) {
      from.col(i) = w->graphs.p.embedded.col(s.set[i].p) - w->graphs.p.embedded.col(s.candidate.p);
      to.col(i) = w->graphs.q.embedded.col(s.set[i].q) - w->graphs.q.embedded.col(s.candidate.q);
    }
    const int quick = bounded_decision(from, to, eps, 1e-6);
    const bool exact = rotation_distortion(w->graphs.p, w->graphs.q, s.set, s.candidate, 3) <= eps;
    if (quick >= 0 && (quick == 1) != exact) ++mismatches;
  }
  for (auto _ : state) {
    accepted = undecided = 0;
    for (const T4Sample& s : w->samples) {
      Eigen::Matrix3d from, to;
      for (int i = 0; i < 3; ++i) {
        from.col(i) =
            w->graphs.p.embedded.col(s.set[i].p) - w->graphs.p.embedded.col(s.candidate.p);
        to.col(i) = w->graphs.q.embedded.col(s.set[i].q) - w->graphs.q.embedded.col(s.candidate.q);
      }
      int quick = bounded_decision(from, to, eps, 1e-6);
      if (quick < 0) {
        ++undecided;
        quick = rotation_distortion(w->graphs.p, w->graphs.q, s.set, s.candidate, 3) <= eps;
      }
      accepted += quick;
    }
    benchmark::DoNotOptimize(accepted);
  }
  state.counters["samples"] = static_cast<double>(w->samples.size());
  state.counters["accepted"] = static_cast<double>(accepted);
  state.counters["undecided"] = static_cast<double>(undecided);
  state.counters["decision_mismatches"] = static_cast<double>(mismatches);
  state.counters["ns_per_test"] = benchmark::Counter(
      static_cast<double>(w->samples.size()) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

}  // namespace

void register_t4_benchmarks() {
  auto workload = std::make_shared<T4Workload>();
  workload->graphs = make_quadruped_pair(22, 23);
  // Random 4-tuples of distinct pairs (1-1), as the search would test them.
  std::mt19937 rng(5);
  const int np = workload->graphs.p.size(), nq = workload->graphs.q.size();
  while (workload->samples.size() < 20000) {
    std::vector<int> ps(np), qs(nq);
    for (int i = 0; i < np; ++i) ps[i] = i;
    for (int i = 0; i < nq; ++i) qs[i] = i;
    std::shuffle(ps.begin(), ps.end(), rng);
    std::shuffle(qs.begin(), qs.end(), rng);
    T4Sample s;
    for (int i = 0; i < 3; ++i) s.set.push_back({ps[i], qs[i]});
    s.candidate = {ps[3], qs[3]};
    workload->samples.push_back(s);
  }
  const std::shared_ptr<const T4Workload> w = workload;
  benchmark::RegisterBenchmark("t4/exact/quadruped_22x23", [w](benchmark::State& s) {
    t4_exact(s, w);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("t4/bounded_prototype/quadruped_22x23", [w](benchmark::State& s) {
    t4_bounded(s, w);
  })->Unit(benchmark::kMillisecond);
}

}  // namespace evbatch::bench
