#pragma once
// Skeleton extraction in a fresh child process. The skeleton itself does not depend on the
// process (core/mesh orders MCF's collapses by halfedge id, not heap address), so a child and an
// in-process extraction give the same bytes; the child is for what it isolates: a CGAL crash (a
// segfault in a CGAL routine fails that model, not the batch) and a hang (killed at the
// per-model timeout).

#include <nlohmann/json.hpp>
#include <string>

#include "evbatch/mesh/extract_skeleton.h"

namespace evbatch::pipeline {

inline constexpr const char* kExtractWorkerCommand = "__extract-skeleton";
// Version of the extraction payload and of what makes it: 7 = repair by defect (self-intersections
// where parts meet removed before their union), remeshing, heap-independent MCF on the input's
// canonical order, and the display proxy.
inline constexpr int kExtractionPayloadVersion = 7;

// Exit code of a child that could not write because the disk is full (ENOSPC's number).
inline constexpr int kExitDiskFull = 28;
// Exit code of a child that ran out of its memory limit.
inline constexpr int kExitTooLarge = 27;

struct ChildLimits {
  double timeout_seconds = 0.0;        // wall clock; 0: none. The child is killed after it.
  unsigned long long memory_bytes = 0;  // RLIMIT_AS of the child; 0: none
};

struct ChildExtraction {
  bool ok = false;
  std::string payload;  // JSON text (see extraction_payload) when ok
  std::string error;    // why not: the mesh's error, a crash signal, a timeout
  double seconds = 0.0;
};

// Runs `executable __extract-skeleton --mesh M --options JSON --out F` in a folder of its own
// under `scratch_dir` and waits for it. The child dies with its parent (PR_SET_PDEATHSIG), runs
// under `limits`, and its folder is locked while it runs. Errors name the mesh once. Throws
// DiskFullError when the child or its folder hit a full disk: that is the run's problem, not the
// model's.
[[nodiscard]] ChildExtraction extract_in_child_process(const std::string& executable,
                                                       const std::string& mesh_path,
                                                       const mesh::SkeletonExtractionOptions& options,
                                                       const ChildLimits& limits,
                                                       const std::string& scratch_dir);

// Removes the folders under `scratch_dir` of extractions that ended without cleaning up (their
// parent was killed): older than `older_than_seconds` and not locked. Returns how many.
int sweep_extraction_scratch(const std::string& scratch_dir, double older_than_seconds);

// The child's side: parses its arguments, extracts, writes the payload. Returns the exit code.
int run_extract_worker(int argc, char** argv);

// In-process extraction to the payload JSON (used by the child and by `evbatch skeleton`).
[[nodiscard]] nlohmann::json extraction_payload(const std::string& mesh_path,
                                                const mesh::SkeletonExtractionOptions& options);

// {"vertices": [x, y, z, ...], "triangles": [i, j, k, ...]}: the display proxy in the payload.
[[nodiscard]] nlohmann::json display_mesh_json(const mesh::TriangleMesh& mesh);

// The absolute path of the running executable (/proc/self/exe).
[[nodiscard]] std::string current_executable();

}  // namespace evbatch::pipeline
