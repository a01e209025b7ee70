#pragma once
// JSON binding of every stage's options struct. Each struct's fields are listed once, in a
// describe() function that a reader (validating: unknown keys and wrong types are errors naming
// their JSON path) and a writer (the canonical JSON used for cache keys and the run record) share.

#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "evbatch/core/collection_consistency.h"
#include "evbatch/core/feature_graph.h"
#include "evbatch/core/match_feature_graphs.h"
#include "evbatch/core/simplify_skeleton.h"
#include "evbatch/eval/label_feature_nodes.h"
#include "evbatch/mesh/extract_skeleton.h"

namespace evbatch::pipeline {

// "<source>: <JSON path>: <problem>"
class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& source, const std::string& json_path, const std::string& problem)
      : std::runtime_error(source + ": " + (json_path.empty() ? "/" : json_path) + ": " + problem),
        json_path_(json_path) {}
  [[nodiscard]] const std::string& json_path() const { return json_path_; }

 private:
  std::string json_path_;
};

struct SkeletonStageOptions {
  mesh::SkeletonExtractionOptions extraction;  // repair + mean curvature flow (cached stage)
  SimplifySkeletonOptions simplify;
  FeatureGraphOptions features;                // descriptors + MDS
  // Extractions per model (1 = one MCF run). With n > 1, run k in 0..n-1 extracts from listing
  // `listing` + k of the same surface (mesh::relisted: another draw of the flow's chaos; run 0 is
  // the single run), each is cached and simplified, and the model keeps the consensus: the
  // simplified skeleton whose feature nodes agree best with the other runs'
  // (core/consensus_skeleton.h). 1..9.
  int consensus_runs = 1;
  // Consensus: feature nodes of two runs correspond within this share of the bounding-box
  // diagonal (dimensionless, the scoring radius tau's scale).
  double consensus_radius = 0.05;
  double extraction_timeout_seconds = 900.0;   // per model, wall clock; the child is killed after
  // Mesh files larger than this fail as "too large" before they are read or hashed (MiB).
  double max_mesh_megabytes = 1024.0;
  // Address-space limit of the extraction child (RLIMIT_AS, MiB); 0 = automatic: 2048 + 256 per
  // MiB of mesh file, at most extraction_memory_cap_megabytes. A child over it fails as "too large".
  double extraction_memory_megabytes = 0.0;
  // The most the automatic limit grants (MiB).
  double extraction_memory_cap_megabytes = 16384.0;

  // Throws std::invalid_argument naming the field unless the timeout and the sizes are positive
  // (the memory limit may be 0, automatic).
  void validate() const;
  // The child's address-space limit in bytes for a mesh file of `mesh_bytes`.
  [[nodiscard]] unsigned long long extraction_memory_bytes(unsigned long long mesh_bytes) const;
};

// The collection stage after all pairs (core/collection_consistency.h).
struct CollectionStageOptions {
  bool enabled = true;  // off is the paper: every pair keeps its own answer
  CollectionConsistencyOptions consistency;
};

struct ReportStageOptions {
  bool enabled = true;     // write output_dir/report/ at the end of a run
  bool pair_pages = true;  // one page per pair (off for very large runs: index and tiles only)
};

// Which per-pair files a run writes besides results.sqlite.
struct OutputStageOptions {
  // pairs/<A>__<B>.json and collection.json are written when the run has at most this many
  // models (0: never). They cost ~16 kB and ~1.7 kB a pair; results.sqlite holds the same results
  // but the vote matrices. Without them the report has no pair pages, --resume recomputes the
  // pairs, and `tag --leave-one-out` and `compatible` have nothing to read. Shards always write
  // their pair files (the merge reads them).
  int pair_files_max_models = 100;

  // Throws std::invalid_argument ("outputs: <field> ...") for a negative limit.
  void validate() const;
};

// Reads `json` (an object) into `options`, starting from its current values.
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  SkeletonStageOptions& options);
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  MatchingOptions& options);
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  eval::LabellingOptions& options);
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  mesh::SkeletonExtractionOptions& options);
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  ReportStageOptions& options);
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  CollectionStageOptions& options);
void read_options(const nlohmann::json& json, const std::string& source, const std::string& path,
                  OutputStageOptions& options);

[[nodiscard]] nlohmann::json options_to_json(const SkeletonStageOptions& options);
[[nodiscard]] nlohmann::json options_to_json(const mesh::SkeletonExtractionOptions& options);
[[nodiscard]] nlohmann::json options_to_json(const MatchingOptions& options);
[[nodiscard]] nlohmann::json options_to_json(const eval::LabellingOptions& options);
[[nodiscard]] nlohmann::json options_to_json(const ReportStageOptions& options);
[[nodiscard]] nlohmann::json options_to_json(const CollectionStageOptions& options);
[[nodiscard]] nlohmann::json options_to_json(const OutputStageOptions& options);

}  // namespace evbatch::pipeline
