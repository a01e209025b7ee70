// evbatch --config RUN.json: the main job (batch_run.h), whole or one shard of it.
#include <CLI/CLI.hpp>
#include <filesystem>

#include "commands.h"
#include "evbatch/pipeline/batch_run.h"
#include "evbatch/pipeline/shard_plan.h"

namespace evbatch::pipeline::commands {
namespace fs = std::filesystem;

void add_batch(CLI::App& app, BatchCommand& c) {
  app.add_option("--config", c.config, "run configuration (JSON); see README")->check(CLI::ExistingFile);
  app.add_option("--threads", c.threads, "worker threads (default: all cores)")->check(CLI::NonNegativeNumber);
  app.add_option("--out", c.out, "output folder (overrides the config's output_dir)");
  app.add_option("--cache", c.cache, "skeleton cache folder (overrides the config's cache_dir)");
  app.add_flag("--resume", c.resume, "finish an interrupted run, reusing its pair results");
  app.add_flag("--quiet", c.quiet, "print only errors");
  app.add_option("--shard", c.shard,
                 "run only shard K of N (K/N) into <output_dir>/shards/K-of-N (docs/cluster.md)");
}

int run_batch(const BatchCommand& c, const std::string& executable) {
  if (c.config.empty()) throw UsageError("--config FILE is required (or a subcommand); see --help");
  RunOptions options;
  options.threads = c.threads;
  options.resume = c.resume;
  options.quiet = c.quiet;
  options.executable = executable;
  if (!c.shard.empty()) {
    try {
      std::tie(options.shard, options.shard_count) = parse_shard_spec(c.shard);
    } catch (const std::invalid_argument& e) {
      throw UsageError(e.what());
    }
  }
  RunConfig config = load_config(c.config);
  if (!c.out.empty()) config.output_dir = fs::absolute(c.out).lexically_normal().string();
  if (!c.cache.empty()) config.cache_dir = fs::absolute(c.cache).lexically_normal().string();
  return pipeline::run_batch(config, options).exit_code;
}

}  // namespace evbatch::pipeline::commands
