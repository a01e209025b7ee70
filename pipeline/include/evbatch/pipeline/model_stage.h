#pragma once
// Per model: mesh -> cached skeleton -> simplified skeleton -> feature graph -> labels.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/simplify_skeleton.h"
#include "evbatch/pipeline/config.h"
#include "evbatch/pipeline/skeleton_cache.h"

namespace evbatch::pipeline {

struct PreparedModel {
  ModelSpec spec;
  bool ok = false;
  std::string failed_stage;  // "mesh", "skeleton", "features", "landmarks"
  std::string error;         // names the file and the problem
  std::string cache_key;     // skeleton cache key (mesh bytes + extraction options + version)
  std::string landmarks_hash;  // content hash of the landmark file ("" without one)
  bool cache_hit = false;
  bool extracted = false;
  std::string cache_problem;  // a corrupt entry (recomputed) or an entry that could not be stored
  nlohmann::json extraction;  // the cached payload minus the skeleton (check, wrap, timings)
  // The 3D display proxy (extract_worker.h's display_mesh_json) as compact JSON text: text takes
  // about half the memory of the parsed document, and it is only read back when exported.
  std::string display_mesh;
  int raw_skeleton_nodes = 0;  // nodes of the skeleton as extracted (its graph is not kept)
  SimplifySkeletonResult simplified;
  FeatureGraph features;
  MdsResult mds;
  double bbox_diagonal = 0.0;
  bool has_ground_truth = false;
  std::vector<std::string> labels;  // per feature: landmark name or ""
  int landmark_count = 0;           // landmarks in the model's file (0 without one)
  nlohmann::json landmark_points = nlohmann::json::array();  // [{name, position}] for the 3D view
  double extraction_seconds = 0.0;  // this run's child process time (0 on a cache hit)
  double feature_seconds = 0.0;     // simplify + descriptors + MDS
};

struct ModelStageContext {
  const RunConfig* config = nullptr;
  const SkeletonCache* cache = nullptr;  // nullptr: always extract, store nothing
  std::string executable;   // for the extraction child process
  std::string scratch_dir;  // where children write their results
};

// The folder extraction children write in when skeletons are cached in `cache_dir`:
// <cache_dir>/tmp (runs, `tag` and the direct subcommands share the convention).
[[nodiscard]] std::string extraction_scratch_dir(const std::string& cache_dir);

// The skeleton cache as a run uses it, checked before the run touches anything else.
class CacheAccess {
 public:
  CacheAccess() = default;
  CacheAccess(CacheAccess&&) noexcept = default;
  CacheAccess& operator=(CacheAccess&&) noexcept = default;
  ~CacheAccess();  // removes a private scratch folder

  std::unique_ptr<SkeletonCache> cache;  // read-only when the folder cannot be written
  std::string scratch_dir;               // where extraction children write
  std::string warning;                   // why the cache is read-only, or empty

 private:
  friend CacheAccess open_cache(const std::string&, double);
  std::string private_scratch_;  // a temporary scratch folder of this process, removed at the end
};

// Opens `cache_dir`, creating it when missing. A folder that cannot be written (a read-only
// file system) is opened read-only with a warning, and extraction then works in a private
// temporary folder. Removes scratch folders of extractions that ended without cleaning up: older
// than `stale_after_seconds` and not locked by a running extraction. Throws std::runtime_error
// naming the path when `cache_dir` exists and is not a folder.
[[nodiscard]] CacheAccess open_cache(const std::string& cache_dir, double stale_after_seconds);

// Never throws for a model's own problems: they come back as ok = false with the reason.
[[nodiscard]] PreparedModel prepare_model(const ModelSpec& spec, const ModelStageContext& context);

// The cache key of a model's skeleton: mesh file bytes, every extraction option, and versions.
[[nodiscard]] std::string skeleton_cache_key(const std::string& mesh_bytes_hash,
                                             const mesh::SkeletonExtractionOptions& options);

}  // namespace evbatch::pipeline
