#include "evbatch/pipeline/commands.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstring>

#include "commands/commands.h"
#include "evbatch/pipeline/extract_worker.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/output_dir.h"

#ifndef EVBATCH_VERSION
#define EVBATCH_VERSION "0.0.0"
#endif

namespace evbatch::pipeline {

int run_command_line(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], kExtractWorkerCommand) == 0) {
    return run_extract_worker(argc, argv);
  }
  CLI::App app{"evbatch: batch semantic shape correspondence by electors voting "
               "(Au et al., Eurographics 2010)"};
  app.set_version_flag("--version", std::string("evbatch ") + EVBATCH_VERSION);
  // Each subcommand's arguments live here, where the parser writes them (commands/<name>.cpp).
  commands::BatchCommand batch;
  commands::MergeCommand merge;
  commands::CollectCommand collect;
  commands::SkeletonCommand skeleton;
  commands::MatchCommand match;
  commands::TagCommand tag;
  commands::CompatibleCommand compatible;
  commands::add_batch(app, batch);
  commands::add_merge(app, merge, batch);
  commands::add_collect(app, collect, batch);
  commands::add_skeleton(app, skeleton);
  commands::add_match(app, match);
  commands::add_tag(app, tag);
  commands::add_compatible(app, compatible);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }

  try {
    const std::string executable = current_executable();
    if (*tag.app) return commands::run_tag(tag, executable);
    if (*compatible.app) return commands::run_compatible(compatible);
    if (*skeleton.app) return commands::run_skeleton(skeleton, executable);
    if (*match.app) return commands::run_match(match, executable);
    if (*merge.app) return commands::run_merge(merge, batch);
    if (*collect.app) return commands::run_collect(collect, batch);
    return commands::run_batch(batch, executable);
  } catch (const commands::UsageError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const ConfigError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const OutputDirError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
}

}  // namespace evbatch::pipeline
