#pragma once
// The run configuration (`evbatch --config zoo.json`): models, pairs, directories and every
// stage's options. Validated on load: unknown keys and wrong types are errors naming the path.

#include <string>
#include <utility>
#include <vector>

#include "evbatch/pipeline/options_json.h"

namespace evbatch::pipeline {

// Longest model id: a pair's files are named "<a>__<b>.json" (and .html), plus an atomic write's
// ".tmp.<pid>.<n>", which must stay within the 255 bytes a file name may have.
inline constexpr std::size_t kMaxModelIdLength = 100;

struct ModelSpec {
  std::string id;         // unique; names output files, so [A-Za-z0-9._-] only, kMaxModelIdLength at most
  std::string mesh;       // absolute path
  std::string landmarks;  // absolute path, or empty when the model has no ground truth
  std::string model_class;
};

enum class PairSelection { kAll, kWithinClass, kList };

struct RunConfig {
  std::string source;  // the config file's path
  std::string name;
  std::vector<ModelSpec> models;  // sorted by id
  PairSelection pair_selection = PairSelection::kAll;
  std::vector<std::pair<std::string, std::string>> pair_list;  // with kList
  std::string output_dir;  // absolute
  std::string cache_dir;   // absolute
  SkeletonStageOptions skeleton;
  MatchingOptions matching;
  // The collection stage after all pairs (core/collection_consistency.h); not part of a pair's
  // fingerprint: pair files hold each pair's own answer, the stage re-chooses from all of them.
  CollectionStageOptions collection;
  eval::LabellingOptions eval;
  ReportStageOptions report;
  OutputStageOptions outputs;
};

// Whether a whole run of `config` writes pairs/<A>__<B>.json (OutputStageOptions).
[[nodiscard]] bool writes_pair_files(const RunConfig& config);

// Throws ConfigError (file and JSON path named) on any problem, including a missing file,
// invalid JSON, duplicate ids, a glob that matches nothing and pair ids that are not models.
[[nodiscard]] RunConfig load_config(const std::string& path);
[[nodiscard]] RunConfig parse_config(const nlohmann::json& json, const std::string& source,
                                     const std::string& base_dir);

// The model pairs of a run as indices into config.models, i < j (ids in order).
[[nodiscard]] std::vector<std::pair<int, int>> select_pairs(const RunConfig& config);

// The models a run prepares, ascending indices into config.models: with a list of pairs only the
// models it names; with "all" or "within_class" every model (one with no partner still gets its
// skeleton). `pairs` is select_pairs(config).
[[nodiscard]] std::vector<int> models_to_prepare(const RunConfig& config,
                                                 const std::vector<std::pair<int, int>>& pairs);

}  // namespace evbatch::pipeline
