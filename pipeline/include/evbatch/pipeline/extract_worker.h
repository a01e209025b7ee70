#pragma once
// Skeleton extraction in a fresh child process (issue #3, determinism). CGAL 5.5's mean
// curvature flow orders edge collapses by heap address, so a second extraction in one process,
// or one beside other threads, can give a different skeleton. A fresh process with address-space
// randomisation disabled allocates identically every time; it also isolates CGAL crashes and
// hangs (killed at the timeout) from the batch.

#include <nlohmann/json.hpp>
#include <string>

#include "evbatch/mesh/extract_skeleton.h"

namespace evbatch::pipeline {

inline constexpr const char* kExtractWorkerCommand = "__extract-skeleton";
// 2: the child runs in its own folder with fixed-length paths (heap layout independent of the
// mesh's and the cache's paths).
inline constexpr int kExtractionPayloadVersion = 3;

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
