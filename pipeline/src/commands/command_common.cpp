#include "command_common.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>

#include "evbatch/eval/method.h"

namespace evbatch::pipeline::commands {
namespace fs = std::filesystem;

const std::vector<std::string>& pairwise_method_names() {
  static const std::vector<std::string> names = {eval::name(eval::Method::kElectorsVoting),
                                                 eval::name(eval::Method::kBestElector),
                                                 eval::name(eval::Method::kAssignment)};
  return names;
}

void add_cache_options(CLI::App& command, CacheArguments& arguments) {
  command.add_option("--cache", arguments.cache_dir,
                     "skeleton cache folder (default: the config's cache_dir; none without --config)");
  command.add_flag("--no-cache", arguments.no_cache, "neither read nor write a skeleton cache");
}

DirectContext direct_context(const std::string& config_path, const CacheArguments& cache) {
  DirectContext context;
  if (!config_path.empty()) context.config = load_config(config_path);
  std::string dir =
      cache.cache_dir.empty() && !config_path.empty() ? context.config.cache_dir : cache.cache_dir;
  if (cache.no_cache) dir.clear();
  if (!dir.empty()) {
    dir = fs::absolute(dir).lexically_normal().string();
    context.cache = open_cache(dir, context.config.skeleton.extraction_timeout_seconds);
    if (!context.cache.warning.empty()) std::fprintf(stderr, "warning: %s\n", context.cache.warning.c_str());
  } else {
    context.cache.scratch_dir = (fs::temp_directory_path() / "evbatch-scratch").string();
  }
  return context;
}

PreparedModel prepare_direct(const std::string& mesh_path, const DirectContext& direct,
                             const std::string& executable) {
  ModelSpec spec;
  spec.id = fs::path(mesh_path).stem().string();
  spec.mesh = fs::absolute(mesh_path).lexically_normal().string();
  const ModelStageContext context{&direct.config, direct.cache.cache.get(), executable,
                                  direct.cache.scratch_dir};
  PreparedModel model = prepare_model(spec, context);
  if (!model.ok) throw std::runtime_error(model.error);
  if (!model.cache_problem.empty()) std::fprintf(stderr, "warning: %s\n", model.cache_problem.c_str());
  return model;
}

}  // namespace evbatch::pipeline::commands
