#pragma once
// Splits a run's pairs into N shards of about equal expected cost (`evbatch --shard K/N`), so
// that N independent processes (a Slurm array) do the work of one run and `evbatch merge`
// combines their results. The plan depends on the config and the mesh file sizes only, so every
// shard and the merge compute the same plan without talking to each other.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "evbatch/pipeline/config.h"

namespace evbatch::pipeline {

struct ShardPlanOptions {
  int shard_count = 1;  // N >= 1
};

struct Shard {
  std::vector<int> pairs;   // indices into select_pairs(config), ascending
  std::vector<int> models;  // indices into config.models that the shard prepares, ascending
  double estimated_cost = 0.0;  // sum of its pairs' cost estimates (relative units)
};

struct ShardPlan {
  std::vector<Shard> shards;        // shards[K-1] is shard K of N
  double max_estimated_cost = 0.0;  // diagnostics: the balance the plan achieved
  double min_estimated_cost = 0.0;
  int model_preparations = 0;       // sum over shards of their model counts (>= models)
};

// Greedy longest-processing-time: pairs by decreasing cost estimate (then pair index) go to the
// shard with the least estimated cost so far; a tie goes to the shard that already prepares
// more of the pair's two models (fewer extra extractions), then to the lowest shard. The
// estimate of a pair is (1 + s_a / S) * (1 + s_b / S), s = mesh file size, S = the median size: a
// |P| * |Q| shape with a floor, since feature counts are unknown before extraction and grow much
// more slowly than mesh size. Models in no pair go to the shard with the fewest models, so the
// merged models.json and skeletons/ are complete. A mesh whose size cannot be read counts as S.
[[nodiscard]] ShardPlan plan_shards(const RunConfig& config,
                                    const std::vector<std::pair<int, int>>& pairs,
                                    const ShardPlanOptions& options);

// "K/N" -> {K, N}; throws std::invalid_argument naming the text unless 1 <= K <= N.
[[nodiscard]] std::pair<int, int> parse_shard_spec(const std::string& text);

// Folder of shard K of N under the output folder: <output_dir>/shards/<K>-of-<N>.
[[nodiscard]] std::string shard_dir(const std::string& output_dir, int shard, int shard_count);

// Hash of everything that decides which pairs exist and what they produce (models, pair
// selection, stage options, N); output and cache folders are not part of it. Each shard records
// it and the merge refuses shards made from another config.
[[nodiscard]] std::string config_fingerprint(const RunConfig& config, int shard_count);

}  // namespace evbatch::pipeline
