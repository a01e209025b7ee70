// evbatch_bench: one Google Benchmark executable for the matching core, the per-model feature
// precomputation and skeleton extraction. docs/performance.md lists the groups and results.
//
// Data found at start-up (cases whose data is absent are not registered; a note says so):
//   EVBATCH_BENCH_DATA   ':'-separated pipeline output folders with skeletons/*.json
//                        (default: <source>/out/smal_r and <source>/out/zoo)
//   EVBATCH_BENCH_MESHES ':'-separated meshes for extract_skeleton/* (default: elephant, homer,
//                        camel and man from Debian's libcgal-demo archive, unpacked to a
//                        temporary folder, and SMAL's dog2.off from the shared data set)
//   EVBATCH_CGAL_DATA_ARCHIVE  the libcgal-demo archive (default
//                        /usr/share/doc/libcgal-dev/data.tar.gz)
// Meshes are read only when --benchmark_filter is unset, ".", "all", negative ("-...") or
// mentions "extract".

#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "bench_registry.h"

namespace {

namespace fs = std::filesystem;

std::vector<std::string> split_paths(const char* value) {
  std::vector<std::string> parts;
  std::stringstream stream(value);
  std::string part;
  while (std::getline(stream, part, ':')) {
    if (!part.empty()) parts.push_back(part);
  }
  return parts;
}

std::string env_or(const char* name, const std::string& fallback) {
  const char* value = std::getenv(name);
  return value != nullptr && *value != '\0' ? std::string(value) : fallback;
}

// Unpacks the few CGAL demo meshes the extraction benchmarks use; returns their paths.
std::vector<std::string> unpack_cgal_meshes(const fs::path& into) {
  const std::string archive =
      env_or("EVBATCH_CGAL_DATA_ARCHIVE", "/usr/share/doc/libcgal-dev/data.tar.gz");
  const std::vector<std::string> names = {"elephant", "homer", "camel", "man"};
  std::vector<std::string> files;
  if (!fs::exists(archive)) {
    std::fprintf(stderr, "evbatch_bench: %s absent: CGAL mesh extraction cases skipped\n",
                 archive.c_str());
    return files;
  }
  std::string command = "tar -xzf '" + archive + "' -C '" + into.string() + "'";
  for (const std::string& name : names) command += " data/meshes/" + name + ".off";
  if (std::system(command.c_str()) != 0) {
    std::fprintf(stderr, "evbatch_bench: could not unpack meshes from %s\n", archive.c_str());
    return files;
  }
  for (const std::string& name : names) {
    files.push_back((into / "data" / "meshes" / (name + ".off")).string());
  }
  return files;
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;

  evbatch::bench::BenchEnvironment environment;
  std::vector<std::string> data_dirs;
  if (const char* value = std::getenv("EVBATCH_BENCH_DATA")) {
    data_dirs = split_paths(value);
  } else {
    data_dirs = {std::string(EVBATCH_SOURCE_DIR) + "/out/smal_r",
                 std::string(EVBATCH_SOURCE_DIR) + "/out/zoo"};
  }
  for (const std::string& dir : data_dirs) {
    evbatch::bench::RealDataSet set = evbatch::bench::load_real_data_set(dir);
    for (const std::string& problem : set.problems) {
      std::fprintf(stderr, "evbatch_bench: skipped %s\n", problem.c_str());
    }
    if (set.models.size() < 2) {
      std::fprintf(stderr, "evbatch_bench: no real skeletons in %s/skeletons: real cases skipped\n",
                   dir.c_str());
      continue;
    }
    environment.real_sets.push_back(std::move(set));
  }

  // Unpacking the CGAL archive takes seconds: only when the filter may select extraction cases.
  const std::string filter = benchmark::GetBenchmarkFilter();
  const bool extraction_wanted = filter.empty() || filter == "." || filter == "all" ||
                                 filter[0] == '-' || filter.find("extract") != std::string::npos;
  fs::path temp_dir;
  if (!extraction_wanted) {
    // nothing to prepare
  } else if (const char* value = std::getenv("EVBATCH_BENCH_MESHES")) {
    environment.mesh_files = split_paths(value);
  } else {
    temp_dir = fs::temp_directory_path() / ("evbatch_bench_" + std::to_string(::getpid()));
    fs::create_directories(temp_dir);
    environment.mesh_files = unpack_cgal_meshes(temp_dir);
    const fs::path dog = fs::path(EVBATCH_SHARED_DIR) / "datasets/smal_r/meshes/dog2.off";
    if (fs::exists(dog)) {
      environment.mesh_files.push_back(dog.string());
    } else {
      std::fprintf(stderr, "evbatch_bench: %s absent: SMAL extraction case skipped\n", dog.c_str());
    }
  }

  evbatch::bench::register_matching_benchmarks(environment);
  evbatch::bench::register_feature_benchmarks(environment);
  evbatch::bench::register_t4_benchmarks();
  evbatch::bench::register_extraction_benchmarks(environment);
  evbatch::bench::register_repair_benchmarks();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (!temp_dir.empty()) {
    std::error_code ignored;
    fs::remove_all(temp_dir, ignored);
  }
  return 0;
}
