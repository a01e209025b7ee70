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
// Version of the extraction payload and of what makes it: 4 = repair by defect, remeshing,
// heap-independent MCF.
inline constexpr int kExtractionPayloadVersion = 4;

struct ChildExtraction {
  bool ok = false;
  std::string payload;  // JSON text (see extraction_payload) when ok
  std::string error;    // why not: the mesh's error, a crash signal, a timeout
  double seconds = 0.0;
};

// Runs `executable __extract-skeleton --mesh M --options JSON --out F` and waits for it.
[[nodiscard]] ChildExtraction extract_in_child_process(const std::string& executable,
                                                       const std::string& mesh_path,
                                                       const mesh::SkeletonExtractionOptions& options,
                                                       double timeout_seconds,
                                                       const std::string& scratch_dir);

// The child's side: parses its arguments, extracts, writes the payload. Returns the exit code.
int run_extract_worker(int argc, char** argv);

// In-process extraction to the payload JSON (used by the child and by `evbatch skeleton`).
[[nodiscard]] nlohmann::json extraction_payload(const std::string& mesh_path,
                                                const mesh::SkeletonExtractionOptions& options);

// The absolute path of the running executable (/proc/self/exe).
[[nodiscard]] std::string current_executable();

}  // namespace evbatch::pipeline
