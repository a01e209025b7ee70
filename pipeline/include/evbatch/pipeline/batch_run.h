#pragma once
// The main job: a TBB flow graph over a model collection (a source, unlimited compute nodes, a
// serial store). Models are prepared in parallel; a pair is matched as soon as both its models
// are ready; the store puts each result into results.sqlite as it comes, and every output after
// the pair stage is made from that database in pair order, so every output file is
// byte-identical for any thread count and no result waits in memory for an earlier pair.
//
// The same job split over N processes (docs/cluster.md): `--shard K/N` runs the pairs of shard K
// (shard_plan.h) into <output_dir>/shards/K-of-N/, `evbatch collect` (run_collect) may run the
// collection stage for each shard's pairs, and run_merge() combines the N shard results into
// exactly the outputs of a single run. The run and the merge end in write_run_outputs().

#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "evbatch/eval/run_files.h"
#include "evbatch/eval/tables.h"
#include "evbatch/pipeline/config.h"
#include "evbatch/pipeline/output_dir.h"
#include "evbatch/pipeline/pair_stage.h"
#include "evbatch/pipeline/results_db.h"

namespace evbatch::pipeline {

struct RunOptions {
  int threads = 0;        // 0: all cores
  bool resume = false;    // reuse pair files of an interrupted run with the same inputs
  bool quiet = false;     // no progress, only errors
  std::string executable; // evbatch itself, for the extraction child processes
  int shard = 0;          // K of `--shard K/N` (1..N); 0: the whole run
  int shard_count = 0;    // N of `--shard K/N`; 0: the whole run
};

struct MergeOptions {
  int shard_count = 0;  // N; 0: the one N found under <output_dir>/shards
  bool quiet = false;   // no progress, only errors
};

struct CollectOptions {
  int shard = 0;        // K of `--shard K/N` (1..N)
  int shard_count = 0;  // N
  bool quiet = false;   // no progress, only errors
};

// The collection stage's answers that `evbatch collect` made in the shards, as a merge counts them.
struct CollectedAnswers {
  int pairs_changed = 0;  // summed over the shards
  double seconds = 0.0;   // the shards' stage times, summed
};

// shard.json's version: a shard's manifest (its models and timings; its pairs are in its
// results.sqlite).
inline constexpr int kShardManifestVersion = 2;

struct RunReport {
  int exit_code = 0;      // 0 completed (failed models are listed), 3 nothing could run
  int models = 0;
  int failed_models = 0;
  int pairs = 0;
  int pairs_matched = 0;
  int pairs_resumed = 0;
  int extractions = 0;
  int cache_hits = 0;
  std::string summary_path;  // summary.json, or shard.json for a shard
};

[[nodiscard]] RunReport run_batch(const RunConfig& config, const RunOptions& options);

// Combines <output_dir>/shards/K-of-N (K = 1..N) into <output_dir>. Throws std::runtime_error
// naming the shard (and file) when a shard is missing, incomplete, or made from another config.
[[nodiscard]] RunReport run_merge(const RunConfig& config, const MergeOptions& options);

// `evbatch collect --shard K/N`: once every shard of N has run, the collection stage for shard
// K's pairs, from the third models' answers in all shards' databases; its answers go into shard
// K's results.sqlite and shard.json records them, so that a merge of shards that all ran it does
// not run the stage itself (docs/cluster.md). Throws std::runtime_error naming the shard and
// file when a shard is missing, unfinished or foreign.
RunReport run_collect(const RunConfig& config, const CollectOptions& options);

// --- The final output writing shared by the single run and the merge. ---

// A model's skeleton exports, the bytes of its three files in skeletons/.
struct ModelExports {
  std::string skeleton_json;  // skeletons/<id>.json
  std::string skeleton_obj;   // skeletons/<id>.obj
  std::string display_json;   // skeletons/<id>.display.json: the 3D display proxy
};

// Each export's file, skeletons/<id><suffix>, and its field: the one list that names them.
inline constexpr std::array<std::pair<const char*, std::string ModelExports::*>, 3>
    kModelExportFiles = {{{".json", &ModelExports::skeleton_json},
                          {".obj", &ModelExports::skeleton_obj},
                          {".display.json", &ModelExports::display_json}}};

// What the outputs need of one model: what a run has in memory, or a merge reads from a shard.
struct ModelOutputs {
  std::string id;
  eval::ModelRecord record;   // its models.json entry
  bool ok = false;
  std::string failed_stage;   // when !ok
  std::string error;          // when !ok
  // Makes the exports (a run, from its prepared model) or reads them (a merge, from the shard)
  // when they are written, one model at a time: a run never holds every model's export text
  // (about 0.35 MB a model). Set when ok; throws std::runtime_error naming a file it cannot read.
  std::function<ModelExports()> exports;
};

// What the pair stage counts as its results come (the results themselves are in results.sqlite,
// which every output is made from).
struct PairTotals {
  int matched = 0;             // ok pairs
  int resumed = 0;             // of those, reused from an earlier run
  double match_seconds = 0.0;  // matching time of the pairs computed (not resumed)
  bool pair_files = true;      // the pairs' files are in pairs/ (RunConfig::writes_pair_files)
  void add(const PairOutcome& outcome);  // outcome.match_seconds < 0 marks a resumed pair
};

// The figures of summary.json that describe the execution, not the results.
struct RunFigures {
  int threads = 0;
  int extractions = 0;
  int cache_hits = 0;
  nlohmann::json timings_seconds = nlohmann::json::object();
};

// The report files an earlier run listed in `dir`: kept until the new report replaces them.
[[nodiscard]] std::set<std::string> previous_report_files(const OutputDir& dir);

// results.sqlite and the names of its staging files, for an output folder's marker.
[[nodiscard]] std::set<std::string> results_db_names();
// The staging path of results.sqlite in `out_dir`, where the pairs are added while they stream.
[[nodiscard]] std::string results_db_staging_path(const std::string& out_dir);

// Writes models.json, skeletons/, tables/, collection.json, results.sqlite, report/ and
// summary.json (last) into the claimed folder `dir`, listing each file in its marker before
// writing it; the pair files are already there, and `db` (results_db.h) holds every pair: the
// collection stage, the tables, summary.json and the report are made from it. `models` in config
// order. Returns the counts of a RunReport. Throws DiskFullError when the disk fills up
// (summary.json is then not written). With `collected`, `db` holds the collection stage's answers
// already (a merge of shards that ran `evbatch collect`) and the stage does not run again.
RunReport write_run_outputs(const RunConfig& config, OutputDir& dir,
                            const std::vector<ModelOutputs>& models, const PairTotals& totals,
                            const RunFigures& figures, ResultsDb& db, bool quiet,
                            const CollectedAnswers* collected = nullptr);

}  // namespace evbatch::pipeline
