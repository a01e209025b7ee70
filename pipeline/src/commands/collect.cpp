// evbatch collect: the collection stage for one shard's pairs, between the shards and the merge
// (batch_run.h, docs/cluster.md).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <stdexcept>
#include <tuple>

#include "commands.h"
#include "evbatch/pipeline/batch_run.h"
#include "evbatch/pipeline/shard_plan.h"

namespace evbatch::pipeline::commands {
namespace fs = std::filesystem;

void add_collect(CLI::App& app, CollectCommand& c, BatchCommand& batch) {
  c.app = app.add_subcommand(
      "collect", "after shards 1/N..N/N: the collection stage for shard K's pairs (K/N), for the merge");
  c.app->add_option("--config", c.config, "the run configuration the shards ran")->check(CLI::ExistingFile);
  c.app->add_option("--out", c.out, "output folder holding shards/ (overrides output_dir)");
  c.app->add_option("--shard", c.shard, "the shard whose pairs it answers (K/N)")->required();
  c.app->add_flag("--quiet", batch.quiet, "print only errors");
}

int run_collect(const CollectCommand& c, const BatchCommand& batch) {
  // --config and --out may also come before the subcommand.
  const std::string config_path = c.config.empty() ? batch.config : c.config;
  const std::string out = c.out.empty() ? batch.out : c.out;
  if (config_path.empty()) throw UsageError("collect: --config FILE is required");
  CollectOptions options;
  try {
    std::tie(options.shard, options.shard_count) = parse_shard_spec(c.shard);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("collect: --shard: ") + e.what());
  }
  options.quiet = batch.quiet;
  RunConfig config = load_config(config_path);
  if (!out.empty()) config.output_dir = fs::absolute(out).lexically_normal().string();
  return pipeline::run_collect(config, options).exit_code;
}

}  // namespace evbatch::pipeline::commands
