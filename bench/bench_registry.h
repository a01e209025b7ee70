#pragma once
// The benchmark groups of evbatch_bench; bench_main.cpp registers them at start-up because
// several depend on data found at run time (real skeletons, meshes).

#include <string>
#include <vector>

#include "real_feature_graphs.h"

namespace evbatch::bench {

struct BenchEnvironment {
  std::vector<RealDataSet> real_sets;   // pipeline runs with skeletons/*.json (may be empty)
  std::vector<std::string> mesh_files;  // meshes for the extraction benchmarks
};

// search_vote/*, match_all/*, voting/*, dfs_vs_bfs/*.
void register_matching_benchmarks(const BenchEnvironment& environment);
// descriptors/*, feature_graph/*.
void register_feature_benchmarks(const BenchEnvironment& environment);
// t4/*: the rotation-distortion test alone: the search's decision and the exact value.
void register_t4_benchmarks();
// extract_skeleton/*.
void register_extraction_benchmarks(const BenchEnvironment& environment);
// repair_mesh/*: a mesh of several parts united.
void register_repair_benchmarks();

}  // namespace evbatch::bench
