#pragma once
// The main job: a TBB flow graph over a model collection (fgbzip2 shape: a source, unlimited
// compute nodes, a sequencer, a serial writer). Models are prepared in parallel; a pair is
// matched as soon as both its models are ready; results reach the writer in pair order, so every
// output file is byte-identical for any thread count.

#include <functional>
#include <string>

#include "evbatch/pipeline/config.h"

namespace evbatch::pipeline {

struct RunOptions {
  int threads = 0;        // 0: all cores
  bool resume = false;    // reuse pair files of an interrupted run with the same inputs
  bool quiet = false;     // no progress, only errors
  std::string executable; // evbatch itself, for the extraction child processes
};

struct RunReport {
  int exit_code = 0;      // 0 completed (failed models are listed), 3 nothing could run
  int models = 0;
  int failed_models = 0;
  int pairs = 0;
  int pairs_matched = 0;
  int pairs_resumed = 0;
  int extractions = 0;
  int cache_hits = 0;
  std::string summary_path;
};

[[nodiscard]] RunReport run_batch(const RunConfig& config, const RunOptions& options);

}  // namespace evbatch::pipeline
