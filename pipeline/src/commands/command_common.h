#pragma once
// What the subcommands share (internal to pipeline/src/commands): the usage error that exits 2,
// and the direct preparation of one mesh that `skeleton` and `match` use.

#include <stdexcept>
#include <string>
#include <vector>

#include "evbatch/pipeline/config.h"
#include "evbatch/pipeline/model_stage.h"
#include "evbatch/pipeline/skeleton_cache.h"

namespace CLI {
class App;
}

namespace evbatch::pipeline::commands {

// A bad argument: the command line exits 2 with "error: <what()>", which names the argument.
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The names of the methods a pair file holds answers of, for --method (the collection stage's
// answers are in collection.json).
[[nodiscard]] const std::vector<std::string>& pairwise_method_names();

// --cache DIR and --no-cache of the direct subcommands.
struct CacheArguments {
  std::string cache_dir;
  bool no_cache = false;
};
void add_cache_options(CLI::App& command, CacheArguments& arguments);

// The direct subcommands (skeleton, match) prepare meshes exactly as a run does (model_stage:
// child-process extraction, simplification, features), with the skeleton cache of --cache, else
// of --config's cache_dir, else none. Options: defaults or the config's.
struct DirectContext {
  RunConfig config;
  CacheAccess cache;
};
[[nodiscard]] DirectContext direct_context(const std::string& config_path, const CacheArguments& cache);
// Throws std::runtime_error with the model's error when it fails.
[[nodiscard]] PreparedModel prepare_direct(const std::string& mesh_path, const DirectContext& direct,
                                           const std::string& executable);

}  // namespace evbatch::pipeline::commands
