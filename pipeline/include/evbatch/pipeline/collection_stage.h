#pragma once
// The collection stage: after all pairs, each pair's correspondence is re-chosen from the whole
// collection's electors-voting answers (core/collection_consistency.h) and scored like the
// pairwise methods. Runs in write_run_outputs over the run's results database, so a single run,
// a resumed run and a merge of shards give the same result.

#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "evbatch/eval/run_files.h"
#include "evbatch/eval/score_pair.h"
#include "evbatch/pipeline/pair_stage.h"
#include "evbatch/pipeline/config.h"

namespace evbatch::pipeline {

struct CollectionStageResult {
  std::map<std::pair<std::string, std::string>, eval::MatchCounts> counts;  // scored pairs (a, b)
  // Scored pairs (a, b): each returned pair's confidence (support over the most a pair can get:
  // direct_weight + one per third model) and verdict.
  std::map<std::pair<std::string, std::string>, std::vector<eval::RatedVerdict>> rated;
  // collection.json's bytes (eval::CollectionFileWriter): every pair's consistent answer with
  // verdicts.
  std::string text;
  // Each pair's entry, by "a|b" (with keep_entries): what the report's pair pages show.
  std::map<std::string, eval::CollectionEntry> entries;
  int pairs = 0;
  int pairs_changed = 0;  // pairs whose answer differs from electors voting's
  double seconds = 0.0;
};

// What run_collection_stage keeps besides the counts.
struct CollectionStageOutputs {
  bool text = true;     // collection.json's bytes (CollectionStageResult::text)
  bool entries = true;  // every pair's entry (CollectionStageResult::entries)
  // Called with each pair's entry as it is made, in pair order (when set).
  std::function<void(const eval::CollectionEntry&)> on_entry;
};

// Reads answered pairs for the collection stage: calls `visit` with each answered pair in pair
// order; with `models` set, only (at least) with the pairs one of whose models is in it.
using AnswerSource = std::function<void(const std::vector<std::string>* models,
                                        const std::function<void(const AnsweredPair&)>& visit)>;

// The collection's models, config order: their records (features, junctions, ok).
// `third_model_answers` gives the answers of the third models (core/collection_consistency.h:
// the first k + 2 of the collection's fixed order, by a hash of the model ids; the stage holds
// those, O(models x k)), `pairs` the pairs to answer, with their own answers, in pair order
// (every pair of a run, or a shard's). Throws std::runtime_error on an inconsistent answer.
[[nodiscard]] CollectionStageResult run_collection_stage(const RunConfig& config,
                                                         const std::vector<eval::ModelRecord>& models,
                                                         const AnswerSource& third_model_answers,
                                                         const AnswerSource& pairs,
                                                         const CollectionStageOutputs& outputs = {});

// The ids of the third models the stage consults for `models` (config order) under `config`.
[[nodiscard]] std::vector<std::string> collection_third_models(const RunConfig& config,
                                                               const std::vector<eval::ModelRecord>& models);

}  // namespace evbatch::pipeline
