#pragma once
// Real feature graphs for the benchmarks: the simplified skeletons a pipeline run wrote to
// <dir>/skeletons/<id>.json ({"id", "skeleton", "features", "labels"}), rebuilt into feature
// graphs with the default FeatureGraphOptions (what the default config uses).

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/skeleton_graph.h"

namespace evbatch::bench {

struct RealModel {
  std::string id;
  std::string source;  // the JSON file
  SkeletonGraph skeleton;
  FeatureNodes feature_nodes;  // cheap: enough to name and choose cases
  // The feature graph (descriptors + MDS, ~0.1 s) is built on first use, so that start-up stays
  // fast when a filter selects other cases.
  [[nodiscard]] const FeatureGraph& features() const;

 private:
  struct Lazy {
    std::once_flag once;
    FeatureGraph graph;
  };
  std::shared_ptr<Lazy> lazy_ = std::make_shared<Lazy>();
};

struct RealDataSet {
  std::string name;  // the run folder's name, e.g. "smal_r" or "zoo"
  std::string dir;
  std::vector<RealModel> models;      // by id
  std::vector<std::string> problems;  // files that could not be read (reported, not fatal)
};

// Reads every <dir>/skeletons/*.json. An absent folder gives an empty set (no problem).
[[nodiscard]] RealDataSet load_real_data_set(const std::string& dir);

}  // namespace evbatch::bench
