// Skeleton extraction (repair + CGAL mean curvature flow + radii) against mesh vertex count.
// Each run takes 0.5 - 5 s, so these run once per repetition. CGAL's MCF is not deterministic
// within one process (heap order), which is fine for timing.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>
#include <memory>

#include "bench_registry.h"
#include "evbatch/mesh/extract_skeleton.h"
#include "evbatch/mesh/read_mesh.h"

namespace evbatch::bench {
namespace {

void extract(benchmark::State& state, const std::shared_ptr<const mesh::TriangleMesh>& input) {
  mesh::SkeletonExtractionResult last;
  for (auto _ : state) {
    last = mesh::extract_skeleton(*input);
    benchmark::DoNotOptimize(last.skeleton.nodes.data());
  }
  state.counters["vertices"] = static_cast<double>(input->vertices.size());
  state.counters["skeletonised_vertices"] = last.skeletonised_vertices;
  state.counters["skeleton_nodes"] = last.skeleton.node_count();
  state.counters["wrapped"] = last.wrapped ? 1 : 0;
  state.counters["repair_ms"] = 1e3 * last.repair_seconds;
  state.counters["mcf_ms"] = 1e3 * last.skeleton_seconds;
  state.counters["radius_ms"] = 1e3 * last.radius_seconds;
}

}  // namespace

void register_extraction_benchmarks(const BenchEnvironment& environment) {
  struct Entry {
    std::string name;
    std::shared_ptr<const mesh::TriangleMesh> mesh;
  };
  std::vector<Entry> entries;
  for (const std::string& file : environment.mesh_files) {
    try {
      auto input = std::make_shared<const mesh::TriangleMesh>(mesh::read_mesh(file));
      entries.push_back({std::filesystem::path(file).stem().string(), input});
    } catch (const std::exception& e) {
      benchmark::RegisterBenchmark(("extract_skeleton/" + file).c_str(),
                                   [message = std::string(e.what())](benchmark::State& s) {
                                     s.SkipWithError(message.c_str());
                                     for (auto _ : s) {
                                     }
                                   });
    }
  }
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.mesh->vertices.size() < b.mesh->vertices.size();
  });
  for (const Entry& entry : entries) {
    const std::string name =
        "extract_skeleton/vertices:" + std::to_string(entry.mesh->vertices.size()) + "/" +
        entry.name;
    benchmark::RegisterBenchmark(name.c_str(),
                                 [input = entry.mesh](benchmark::State& s) { extract(s, input); })
        ->Unit(benchmark::kMillisecond)
        ->Iterations(1);
  }
}

}  // namespace evbatch::bench
