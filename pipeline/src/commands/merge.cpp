// evbatch merge: combines the shards of a run into its outputs (batch_run.h, docs/cluster.md).
#include <CLI/CLI.hpp>
#include <filesystem>

#include "commands.h"
#include "evbatch/pipeline/batch_run.h"

namespace evbatch::pipeline::commands {
namespace fs = std::filesystem;

void add_merge(CLI::App& app, MergeCommand& c, BatchCommand& batch) {
  c.app = app.add_subcommand("merge", "combine shards 1/N..N/N into one run's outputs");
  c.app->add_option("--config", c.config, "the run configuration the shards ran")->check(CLI::ExistingFile);
  c.app->add_option("--out", c.out, "output folder holding shards/ (overrides output_dir)");
  c.app->add_option("--shards", c.shards, "N (default: the one N found under shards/)")
      ->check(CLI::PositiveNumber);
  c.app->add_flag("--quiet", batch.quiet, "print only errors");
}

int run_merge(const MergeCommand& c, const BatchCommand& batch) {
  // --config and --out may also come before the subcommand.
  const std::string config_path = c.config.empty() ? batch.config : c.config;
  const std::string out = c.out.empty() ? batch.out : c.out;
  if (config_path.empty()) throw UsageError("merge: --config FILE is required");
  RunConfig config = load_config(config_path);
  if (!out.empty()) config.output_dir = fs::absolute(out).lexically_normal().string();
  return pipeline::run_merge(config, {c.shards, batch.quiet}).exit_code;
}

}  // namespace evbatch::pipeline::commands
