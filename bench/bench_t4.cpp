// T4 (rotation distortion, §4.2) in isolation: the test that dominates the search's time.
// t4/exact_value computes RD itself (rotation_distortion, d = 3); t4/decision is what the
// search does per candidate: test_rotation_distortion on moments prepared once per set, which
// decides RD <= eps_RD from a threshold comparison without RD. decision_mismatches checks,
// untimed, that both agree on every sample. t4/batch/lanes_N: test_rotation_batch at N
// candidates per vector on runs of 16 candidates sharing one set's moments.

#include <benchmark/benchmark.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <string>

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

void t4_decision(benchmark::State& state, const std::shared_ptr<const T4Workload>& w) {
  const double eps = ElectorsSearchOptions{}.epsilon_rd;
  const FeatureGraph& P = w->graphs.p;
  const FeatureGraph& Q = w->graphs.q;
  std::vector<RotationMoments> moments(w->samples.size());
  std::int64_t mismatches = 0;
  for (std::size_t k = 0; k < w->samples.size(); ++k) {  // preparation and check, untimed
    const T4Sample& s = w->samples[k];
    for (const FeaturePair& pair : s.set) moments[k].add(P.embedded.col(pair.p), Q.embedded.col(pair.q));
    const bool decided = test_rotation_distortion(moments[k], P.embedded.col(s.candidate.p),
                                                  Q.embedded.col(s.candidate.q), eps)
                             .verdict == RotationVerdict::kPass;
    const bool exact = rotation_distortion(P, Q, s.set, s.candidate, 3) <= eps;
    mismatches += decided != exact;
  }
  std::int64_t accepted = 0;
  for (auto _ : state) {
    accepted = 0;
    for (std::size_t k = 0; k < w->samples.size(); ++k) {
      const T4Sample& s = w->samples[k];
      accepted += test_rotation_distortion(moments[k], P.embedded.col(s.candidate.p),
                                           Q.embedded.col(s.candidate.q), eps)
                      .verdict == RotationVerdict::kPass;
    }
    benchmark::DoNotOptimize(accepted);
  }
  state.counters["samples"] = static_cast<double>(w->samples.size());
  state.counters["accepted"] = static_cast<double>(accepted);
  state.counters["decision_mismatches"] = static_cast<double>(mismatches);
  state.counters["ns_per_test"] = benchmark::Counter(
      static_cast<double>(w->samples.size()) * 1e-9,
      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
}

// test_rotation_batch as the search calls it: runs of 16 candidates share one set's moments
// (one tree node's candidates), `lanes` per vector (1: one at a time; 2: pairs).
void t4_batch(benchmark::State& state, const std::shared_ptr<const T4Workload>& w, int lanes) {
  const double eps = ElectorsSearchOptions{}.epsilon_rd;
  const FeatureGraph& P = w->graphs.p;
  const FeatureGraph& Q = w->graphs.q;
  constexpr std::size_t kRun = 16;
  std::vector<RotationMoments> moments((w->samples.size() + kRun - 1) / kRun);
  std::vector<RotationRequest> requests;
  for (std::size_t k = 0; k < w->samples.size(); ++k) {
    const T4Sample& s = w->samples[k];
    if (k % kRun == 0) {
      for (const FeaturePair& pair : s.set) {
        moments[k / kRun].add(P.embedded.col(pair.p), Q.embedded.col(pair.q));
      }
    }
    requests.push_back({&moments[k / kRun], P.embedded.col(s.candidate.p).data(),
                        Q.embedded.col(s.candidate.q).data()});
  }
  std::vector<RotationVerdict> verdicts(requests.size());
  for (auto _ : state) {
    test_rotation_batch(requests, eps, 1e-6, verdicts, lanes);
    benchmark::DoNotOptimize(verdicts.data());
  }
  std::int64_t accepted = 0;
  for (const RotationVerdict v : verdicts) accepted += v == RotationVerdict::kPass;
  state.counters["lanes"] = lanes;
  state.counters["widest_lanes_here"] = widest_rotation_lanes();
  state.counters["accepted"] = static_cast<double>(accepted);
  state.counters["ns_per_test"] = benchmark::Counter(
      static_cast<double>(requests.size()) * 1e-9,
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
  benchmark::RegisterBenchmark("t4/exact_value/quadruped_22x23", [w](benchmark::State& s) {
    t4_exact(s, w);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark("t4/decision/quadruped_22x23", [w](benchmark::State& s) {
    t4_decision(s, w);
  })->Unit(benchmark::kMillisecond);
  for (const int lanes : {1, 2, 4, 8}) {
    benchmark::RegisterBenchmark(
        ("t4/batch/lanes_" + std::to_string(lanes) + "/quadruped_22x23").c_str(),
        [w, lanes](benchmark::State& s) { t4_batch(s, w, lanes); })
        ->Unit(benchmark::kMillisecond);
  }
}

}  // namespace evbatch::bench
