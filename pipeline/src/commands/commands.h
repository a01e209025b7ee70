#pragma once
// The subcommands of the evbatch command line (internal to pipeline/src/commands), one file each:
// add_X declares X's arguments on the parser, run_X runs it and returns the exit status (0 ok,
// 2 bad usage, 3 nothing could run). run_X throws UsageError for a bad argument and
// std::runtime_error for I/O and format problems; run_command_line reports both.

#include <string>
#include <vector>

#include "command_common.h"

namespace evbatch::pipeline::commands {

// evbatch --config RUN.json [--out DIR] [--cache DIR] [--threads N] [--resume] [--shard K/N]
struct BatchCommand {
  std::string config, out, cache, shard;
  int threads = 0;
  bool resume = false;
  bool quiet = false;
};
void add_batch(CLI::App& app, BatchCommand& command);
int run_batch(const BatchCommand& command, const std::string& executable);

// evbatch merge --config RUN.json [--out DIR] [--shards N]
struct MergeCommand {
  CLI::App* app = nullptr;
  std::string config, out;
  int shards = 0;
};
void add_merge(CLI::App& app, MergeCommand& command, BatchCommand& batch);
int run_merge(const MergeCommand& command, const BatchCommand& batch);

// evbatch collect --config RUN.json --shard K/N [--out DIR]
struct CollectCommand {
  CLI::App* app = nullptr;
  std::string config, out, shard;
};
void add_collect(CLI::App& app, CollectCommand& command, BatchCommand& batch);
int run_collect(const CollectCommand& command, const BatchCommand& batch);

// evbatch skeleton MESH [--json F] [--obj F] [--config RUN.json] [--cache DIR | --no-cache]
struct SkeletonCommand {
  CLI::App* app = nullptr;
  std::string mesh, json, obj, config;
  CacheArguments cache;
};
void add_skeleton(CLI::App& app, SkeletonCommand& command);
int run_skeleton(const SkeletonCommand& command, const std::string& executable);

// evbatch match A B [--config RUN.json] [--out F] [--require P:Q]... [--cache DIR | --no-cache]
struct MatchCommand {
  CLI::App* app = nullptr;
  std::string mesh_a, mesh_b, config, out;
  std::vector<std::string> required_pairs;
  CacheArguments cache;
};
void add_match(CLI::App& app, MatchCommand& command);
int run_match(const MatchCommand& command, const std::string& executable);

// evbatch tag MESH --config TRAINING.json [--out F] [--class C] [--exclude ID]... [--landmarks L]
// evbatch tag --leave-one-out --run OUTPUT_DIR [--within-class] [--out DIR]
// (the paper's §7 tagging; docs/applications.md)
struct TagCommand {
  CLI::App* app = nullptr;
  std::string mesh;                  // the new model (tag mode)
  std::string config;                // training set: a run config (tag mode; optional with --run)
  std::string run_dir;               // a finished run's output folder (leave-one-out)
  std::string out;                   // tag: JSON file; leave-one-out: folder (default RUN/tagging)
  std::string model_class;           // tag: train only on models of this class ("" = all)
  std::vector<std::string> exclude;  // tag: training model ids to leave out
  std::string landmarks;             // tag: the new model's landmarks, to score the tags
  std::string method = "electors_voting";  // which returned pairs to use
  bool leave_one_out = false;
  bool within_class = false;           // leave-one-out: train only on same-class models
  double min_majority_fraction = 0.5;  // §7: majority must be >= this x training-set size
};
void add_tag(CLI::App& app, TagCommand& command);
int run_tag(const TagCommand& command, const std::string& executable);

// evbatch compatible --run OUTPUT_DIR --pair A__B --out DIR [--method M] [--no-split]
// (the paper's §7 compatible skeletons)
struct CompatibleCommand {
  CLI::App* app = nullptr;
  std::string run_dir;
  std::string pair;  // "A__B", a pair file's stem
  std::string out;
  std::string method = "electors_voting";
  bool no_split = false;
};
void add_compatible(CLI::App& app, CompatibleCommand& command);
int run_compatible(const CompatibleCommand& command);

}  // namespace evbatch::pipeline::commands
