#include "evbatch/pipeline/model_stage.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <optional>
#include <system_error>

#include "evbatch/core/consensus_skeleton.h"
#include "evbatch/eval/label_feature_nodes.h"
#include "evbatch/eval/landmarks.h"
#include "evbatch/mesh/read_mesh.h"
#include "evbatch/pipeline/content_hash.h"
#include "evbatch/pipeline/extract_worker.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/skeleton_io.h"

namespace evbatch::pipeline {
using nlohmann::json;

namespace {
double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

PreparedModel fail(PreparedModel model, std::string stage, std::string error) {
  model.ok = false;
  model.failed_stage = std::move(stage);
  model.error = std::move(error);
  return model;
}

// Parses a payload (from the cache or a child) into the model; throws on a malformed payload.
// Fills the extraction fields of `model` and returns the skeleton as extracted.
SkeletonGraph take_payload(PreparedModel& model, const std::string& text, const std::string& source) {
  json payload = json::parse(text);
  if (payload.value("format", "") != "evbatch.skeleton_extraction" ||
      payload.value("version", 0) != kExtractionPayloadVersion) {
    throw std::runtime_error(source + ": not an evbatch skeleton extraction payload");
  }
  SkeletonGraph raw = skeleton_from_json(payload.at("skeleton"), source);
  payload.erase("skeleton");
  // Exported beside the skeleton, not in models.json.
  model.display_mesh = payload.at("display_mesh").dump();
  model.display_mesh.shrink_to_fit();  // dump() grows it geometrically; it is kept to the end
  payload.erase("display_mesh");
  model.bbox_diagonal = payload.at("input_check").at("bbox_diagonal").get<double>();
  model.extraction = std::move(payload);
  model.raw_skeleton_nodes = raw.node_count();
  return raw;
}

// One extraction with `options`: the cache, else a fresh child process (stored in the cache);
// a corrupt entry is reported in cache_problem and recomputed. Fills the model's extraction
// fields; nullopt with the model failed ("skeleton") when the child or its payload fails.
std::optional<SkeletonGraph> raw_skeleton(PreparedModel& model,
                                          const mesh::SkeletonExtractionOptions& options,
                                          const std::string& mesh_hash, std::uint64_t mesh_bytes,
                                          const ModelStageContext& context) {
  const RunConfig& config = *context.config;
  const ModelSpec& spec = model.spec;
  model.cache_key = skeleton_cache_key(mesh_hash, options);
  const SkeletonCache::LoadResult cached =
      context.cache != nullptr ? context.cache->load(model.cache_key) : SkeletonCache::LoadResult{};
  if (cached.status == SkeletonCache::LoadResult::kHit) {
    try {
      SkeletonGraph raw = take_payload(model, cached.payload, context.cache->entry_path(model.cache_key));
      model.cache_hit = true;
      return raw;
    } catch (const std::exception& e) {
      model.cache_problem = std::string(e.what()) + " (recomputed)";
    }
  } else if (cached.status == SkeletonCache::LoadResult::kCorrupt) {
    model.cache_problem = cached.problem + " (recomputed)";
  }
  ChildLimits limits;
  limits.timeout_seconds = config.skeleton.extraction_timeout_seconds;
  limits.memory_bytes = config.skeleton.extraction_memory_bytes(mesh_bytes);
  const ChildExtraction child =
      extract_in_child_process(context.executable, spec.mesh, options, limits, context.scratch_dir);
  model.extraction_seconds = child.seconds;
  model.extracted = true;
  auto failed = [&](std::string error) -> std::optional<SkeletonGraph> {
    model.ok = false;
    model.failed_stage = "skeleton";
    model.error = std::move(error);
    return std::nullopt;
  };
  if (!child.ok) return failed(child.error);
  SkeletonGraph raw;
  try {
    raw = take_payload(model, child.payload, spec.mesh);
  } catch (const std::exception& e) {
    return failed(e.what());
  }
  if (context.cache != nullptr) {
    // A cache that cannot take the entry costs a recomputation next time, not this model; a
    // full disk stops the run (DiskFullError).
    try {
      context.cache->store(model.cache_key, child.payload);
    } catch (const std::system_error& e) {
      if (is_disk_full_errno(e.code().value())) throw DiskFullError(context.cache->directory(), e.what());
      model.cache_problem += (model.cache_problem.empty() ? "" : "; ") +
                             std::string("skeleton not cached: ") + e.what();
    }
  }
  return raw;
}
}  // namespace

std::string skeleton_cache_key(const std::string& mesh_bytes_hash,
                               const mesh::SkeletonExtractionOptions& options) {
  // No executable fingerprint: skeletons are the same bytes from any build (the MCF order is
  // heap-independent), so a rebuild reuses the cache.
  json versions = {{"payload", kExtractionPayloadVersion},
                   {"skeleton_json", kSkeletonJsonVersion}};
  return make_cache_key(mesh_bytes_hash, options_to_json(options).dump() + versions.dump(),
                        kExtractionPayloadVersion);
}

std::string extraction_scratch_dir(const std::string& cache_dir) {
  return (std::filesystem::path(cache_dir) / "tmp").string();
}

CacheAccess::~CacheAccess() {
  if (private_scratch_.empty()) return;
  std::error_code error;
  std::filesystem::remove_all(private_scratch_, error);
}

CacheAccess open_cache(const std::string& cache_dir, double stale_after_seconds) {
  namespace fs = std::filesystem;
  CacheAccess access;
  std::error_code error;
  const fs::file_status status = fs::status(cache_dir, error);
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw std::runtime_error("cache_dir " + cache_dir + " exists and is not a folder");
  }
  bool writable = false;
  try {
    access.cache = std::make_unique<SkeletonCache>(cache_dir);
    // A probe file tells a read-only file system (or folder) apart; root passes mode bits.
    const std::string scratch = extraction_scratch_dir(cache_dir);
    fs::create_directories(scratch, error);
    const std::string probe = scratch + "/.probe." + std::to_string(::getpid());
    const int fd = error ? -1 : ::open(probe.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      ::unlink(probe.c_str());
      writable = true;
    } else {
      if (!error) error = std::error_code(errno, std::generic_category());
      if (is_disk_full_errno(error.value())) throw DiskFullError(scratch);
    }
  } catch (const DiskFullError&) {
    throw;
  } catch (const std::exception& e) {
    error = std::error_code(EROFS, std::generic_category());
    access.warning = e.what();
  }
  if (writable) {
    access.scratch_dir = extraction_scratch_dir(cache_dir);
    sweep_extraction_scratch(access.scratch_dir, stale_after_seconds);
    access.cache->sweep_temporaries();
    return access;
  }
  SkeletonCacheOptions read_only;
  read_only.read_only = true;
  access.cache = fs::is_directory(cache_dir) ? std::make_unique<SkeletonCache>(cache_dir, read_only)
                                             : nullptr;
  if (access.warning.empty()) access.warning = cache_dir + ": " + error.message();
  access.warning = "skeleton cache " + cache_dir + " cannot be written (" + access.warning +
                   "): " + (access.cache ? "reading what it holds, computing the rest in memory"
                                         : "computing every skeleton in memory");
  char pattern[] = "/tmp/evbatch-scratch.XXXXXX";
  const char* temporary = ::mkdtemp(pattern);
  if (temporary == nullptr) {
    throw std::runtime_error(std::string("cannot create a scratch folder under /tmp: ") +
                             std::strerror(errno));
  }
  access.scratch_dir = access.private_scratch_ = temporary;
  return access;
}

PreparedModel prepare_model(const ModelSpec& spec, const ModelStageContext& context) {
  PreparedModel model;
  model.spec = spec;
  const RunConfig& config = *context.config;
  const mesh::SkeletonExtractionOptions& extraction = config.skeleton.extraction;
  std::string mesh_hash;
  std::uint64_t mesh_bytes = 0;
  try {
    // Only a regular file, within the size limit, is hashed or read: a FIFO or a device
    // (/dev/zero behind a symlink) would block or never end.
    const auto limit = static_cast<std::uint64_t>(config.skeleton.max_mesh_megabytes * 1024 * 1024);
    ContentHasher hasher;
    hasher.update_file(spec.mesh, limit, &mesh_bytes);
    mesh_hash = hasher.hex();
  } catch (const std::exception& e) {
    return fail(std::move(model), "mesh", e.what());
  }
  // Skeleton: each run from the cache, else a fresh child process; a corrupt entry is reported
  // and recomputed. With consensus runs, the model keeps the chosen run's extraction record.
  const int runs = config.skeleton.consensus_runs;
  std::vector<PreparedModel> members;
  std::vector<int> run_numbers;  // members[i] is run run_numbers[i]
  std::vector<SimplifySkeletonResult> simplified_results;  // members[i]'s simplification
  nlohmann::json failed_runs = nlohmann::json::array();
  double extraction_seconds = 0.0, simplify_seconds = 0.0;
  bool all_hits = true, any_extracted = false;
  std::string cache_problems;
  for (int run = 0; run < runs; ++run) {
    mesh::SkeletonExtractionOptions options = extraction;
    options.listing += run;
    PreparedModel member;
    member.spec = spec;
    std::optional<SkeletonGraph> raw =
        raw_skeleton(member, options, mesh_hash, mesh_bytes, context);
    extraction_seconds += member.extraction_seconds;
    all_hits = all_hits && member.cache_hit;
    any_extracted = any_extracted || member.extracted;
    if (!member.cache_problem.empty()) {
      cache_problems += (cache_problems.empty() ? "" : "; ") + member.cache_problem;
    }
    if (!raw) {
      if (runs == 1) return member;  // failed in raw_skeleton, with its stage and reason
      failed_runs.push_back({{"run", run}, {"error", member.error}});
      continue;
    }
    const auto simplify_start = std::chrono::steady_clock::now();
    try {
      simplified_results.push_back(simplify_skeleton(*raw, config.skeleton.simplify));
      simplify_seconds += seconds_since(simplify_start);
    } catch (const std::exception& e) {
      std::string error = spec.mesh + ": " + e.what();
      if (runs == 1) return fail(std::move(member), "features", std::move(error));
      failed_runs.push_back({{"run", run}, {"error", std::move(error)}});
      continue;
    }
    members.push_back(std::move(member));
    run_numbers.push_back(run);
  }
  if (members.empty()) {
    model.extraction_seconds = extraction_seconds;
    model.extracted = any_extracted;
    return fail(std::move(model), "skeleton",
                "every consensus run failed; run 0: " + failed_runs.at(0).at("error").get<std::string>());
  }
  std::size_t chosen = 0;
  nlohmann::json consensus;
  if (runs > 1) {
    ConsensusSkeletonOptions consensus_options;
    consensus_options.match_radius = config.skeleton.consensus_radius * members[0].bbox_diagonal;
    std::vector<SkeletonGraph> simplified_runs;
    for (const SimplifySkeletonResult& r : simplified_results) simplified_runs.push_back(r.skeleton);
    const ConsensusSkeletonResult picked = consensus_skeleton(simplified_runs, consensus_options);
    chosen = static_cast<std::size_t>(picked.chosen);
    consensus = {{"runs", runs},
                 {"kept_runs", run_numbers},
                 {"chosen_run", run_numbers[chosen]},
                 {"disagreement", picked.disagreement},
                 {"failed_runs", failed_runs}};
  }
  PreparedModel& kept = members[chosen];
  model.cache_key = kept.cache_key;
  model.extraction = std::move(kept.extraction);
  if (runs > 1) model.extraction["consensus"] = std::move(consensus);
  model.display_mesh = std::move(kept.display_mesh);
  model.bbox_diagonal = kept.bbox_diagonal;
  model.raw_skeleton_nodes = kept.raw_skeleton_nodes;
  model.cache_hit = all_hits;
  model.extracted = any_extracted;
  model.extraction_seconds = extraction_seconds;
  model.cache_problem = cache_problems;

  const auto start = std::chrono::steady_clock::now();
  try {
    model.simplified = std::move(simplified_results[chosen]);
    FeatureGraphResult built = build_feature_graph(model.simplified.skeleton, config.skeleton.features);
    model.features = std::move(built.graph);
    model.mds = built.mds;
  } catch (const std::exception& e) {
    return fail(std::move(model), "features", spec.mesh + ": " + e.what());
  }
  model.feature_seconds = simplify_seconds + seconds_since(start);

  if (!spec.landmarks.empty()) {
    try {
      model.landmarks_hash = content_hash_hex(read_file(spec.landmarks));
      const eval::LandmarkSet landmarks = eval::read_landmarks_file(spec.landmarks);
      if (landmarks.model != spec.id) {
        throw std::runtime_error(spec.landmarks + ": holds the landmarks of model '" +
                                 landmarks.model + "', not of '" + spec.id + "'");
      }
      bool needs_vertices = false;
      for (const eval::Landmark& l : landmarks.landmarks) needs_vertices |= l.vertex.has_value();
      std::vector<Eigen::Vector3d> vertices;
      if (needs_vertices) vertices = mesh::read_mesh(spec.mesh).vertices;
      const std::vector<Eigen::Vector3d> points =
          eval::resolve_landmark_points(landmarks, vertices, spec.landmarks);
      std::vector<Eigen::Vector3d> positions;
      for (int f = 0; f < model.features.size(); ++f) positions.push_back(model.features.position.col(f));
      model.labels = eval::label_feature_nodes(positions, model.features.kind, landmarks, points,
                                               model.bbox_diagonal, config.eval);
      model.landmark_count = static_cast<int>(landmarks.landmarks.size());
      for (std::size_t k = 0; k < landmarks.landmarks.size() && k < points.size(); ++k) {
        model.landmark_points.push_back(
            {{"name", landmarks.landmarks[k].name},
             {"position", {points[k].x(), points[k].y(), points[k].z()}}});
      }
      model.has_ground_truth = true;
    } catch (const std::exception& e) {
      return fail(std::move(model), "landmarks", e.what());
    }
  } else {
    model.labels.assign(model.features.size(), "");
  }
  model.ok = true;
  return model;
}

}  // namespace evbatch::pipeline
