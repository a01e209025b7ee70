#pragma once
// Per model pair: electors voting and the baselines, scored against the labels.

#include <nlohmann/json.hpp>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "evbatch/eval/run_files.h"
#include "evbatch/eval/tables.h"
#include "evbatch/pipeline/model_stage.h"

namespace evbatch::pipeline {

// What the collection stage (core/collection_consistency.h) needs of one pair: its electors
// voting answer and both models' feature counts and labels.
struct PairAnswer {
  std::vector<MatchedPair> pairs;  // electors voting's pairs (after refinement)
  int features_a = 0, junctions_a = 0, features_b = 0, junctions_b = 0;
  // Per feature node, "" = unlabelled; shared by every answer of a model.
  std::shared_ptr<const std::vector<std::string>> labels_a, labels_b;
};

// An ok pair's answer as the collection stage reads it.
struct AnsweredPair {
  int sequence = 0;  // the pair's position in the run's pair list (its id in results.sqlite)
  std::string a, b;  // model ids
  bool scored = false;
  bool truncated = false;
  std::int64_t electors = 0;
  PairAnswer answer;
};

// One pair's result on its way from the matchers to the store (and results.sqlite).
struct PairOutcome {
  int sequence = 0;           // position in the run's pair list
  std::string a, b;           // model ids, a < b
  bool ok = false;
  std::string error;          // when !ok: which model failed, or the matcher's error
  // The pair file (deterministic: no timings), when ok; released once stored.
  std::optional<eval::PairFile> file;
  double match_seconds = 0.0;  // < 0: reused from an earlier run
  // >= 0: a resumed pair whose results are the run database's stored pair at this position in
  // ResultsDb::stored_pairs(); the other fields but `sequence` are then not set.
  int stored = -1;
};

// Hash of everything a pair's result depends on: both skeleton keys, landmark files, and the
// skeleton, matching and eval options.
[[nodiscard]] std::string pair_fingerprint(const PreparedModel& a, const PreparedModel& b,
                                           const RunConfig& config);

// Matches the pair and makes its pair file.
[[nodiscard]] PairOutcome match_pair(int sequence, const PreparedModel& a, const PreparedModel& b,
                                     const RunConfig& config);

// The outcome of a pair file written by an earlier run, with the file (for --resume). Returns
// false when the file is absent, unreadable, edited or its fingerprint differs.
[[nodiscard]] bool load_pair_outcome(const std::string& path, const std::string& fingerprint,
                                     int sequence, PairOutcome& outcome);

[[nodiscard]] std::string pair_file_name(const std::string& a, const std::string& b);

}  // namespace evbatch::pipeline
