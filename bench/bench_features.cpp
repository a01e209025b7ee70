// Per-model feature precomputation against skeletal node count: descriptors (geodesics,
// centricity, path length and radius) and the full feature graph (descriptors + SMACOF MDS).

#include <benchmark/benchmark.h>

#include <algorithm>
#include <memory>

#include "bench_registry.h"
#include "evbatch/core/feature_graph.h"
#include "evbatch/core/skeleton_descriptors.h"
#include "synthetic_skeleton.h"

namespace evbatch::bench {
namespace {

using SkeletonPtr = std::shared_ptr<const SkeletonGraph>;

void descriptors(benchmark::State& state, const SkeletonPtr& skeleton) {
  int features = 0;
  for (auto _ : state) {
    const SkeletonDescriptors d = compute_skeleton_descriptors(*skeleton);
    features = d.features.size();
    benchmark::DoNotOptimize(d.path_length.data());
  }
  state.counters["skeleton_nodes"] = skeleton->node_count();
  state.counters["features"] = features;
}

void feature_graph(benchmark::State& state, const SkeletonPtr& skeleton) {
  FeatureGraphResult last;
  for (auto _ : state) {
    last = build_feature_graph(*skeleton);
    benchmark::DoNotOptimize(last.graph.embedded.data());
  }
  state.counters["skeleton_nodes"] = skeleton->node_count();
  state.counters["features"] = last.graph.size();
  state.counters["descriptor_ms"] = 1e3 * last.descriptor_seconds;
  state.counters["mds_ms"] = 1e3 * last.mds_seconds;
  state.counters["mds_iterations"] = last.mds.iterations;
}

void register_pair(const std::string& name, const SkeletonPtr& skeleton) {
  benchmark::RegisterBenchmark(("descriptors/" + name).c_str(), [skeleton](benchmark::State& s) {
    descriptors(s, skeleton);
  })->Unit(benchmark::kMillisecond);
  benchmark::RegisterBenchmark(("feature_graph/" + name).c_str(), [skeleton](benchmark::State& s) {
    feature_graph(s, skeleton);
  })->Unit(benchmark::kMillisecond);
}

}  // namespace

void register_feature_benchmarks(const BenchEnvironment& environment) {
  // A 22-feature random tree (10 junctions) sampled ever more densely: the node count grows,
  // the feature count stays.
  for (const double density : {10.0, 20.0, 40.0, 80.0, 160.0}) {
    auto skeleton =
        std::make_shared<const SkeletonGraph>(testing::make_random_tree(10, 3, 0, density));
    register_pair("tree22/nodes:" + std::to_string(skeleton->node_count()), skeleton);
  }
  // Real skeletons: the smallest and the largest of each data set.
  for (const RealDataSet& set : environment.real_sets) {
    if (set.models.empty()) continue;
    auto by_nodes = [](const RealModel& a, const RealModel& b) {
      return a.skeleton.node_count() < b.skeleton.node_count();
    };
    const auto [smallest, largest] =
        std::minmax_element(set.models.begin(), set.models.end(), by_nodes);
    for (const RealModel* m : {&*smallest, &*largest}) {
      register_pair(
          "real/" + set.name + "/" + m->id + "/nodes:" + std::to_string(m->skeleton.node_count()),
          std::make_shared<const SkeletonGraph>(m->skeleton));
      if (smallest == largest) break;
    }
  }
}

}  // namespace evbatch::bench
