#pragma once
// The paper's §7 applications on the command line (docs/applications.md):
//   evbatch tag MESH --config TRAINING.json [--out F] [--class C] [--exclude ID]... [--landmarks L]
//   evbatch tag --leave-one-out --run OUTPUT_DIR [--within-class] [--out DIR]
//   evbatch compatible --run OUTPUT_DIR --pair A__B --out DIR [--no-split]

#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace evbatch::pipeline {

struct TagCommandArguments {
  // tag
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
  // compatible
  std::string compatible_run_dir;
  std::string pair;  // "A__B", a pair file's stem
  std::string compatible_out;
  std::string compatible_method = "electors_voting";
  bool no_split = false;
};

struct TagCommands {
  CLI::App* tag = nullptr;
  CLI::App* compatible = nullptr;
  TagCommandArguments args;
  [[nodiscard]] bool selected() const;
};

// Adds the `tag` and `compatible` subcommands to `app`. The result must outlive parsing (the
// options write into it), hence the pointer.
[[nodiscard]] std::unique_ptr<TagCommands> add_tag_commands(CLI::App& app);

// Runs whichever of the two was selected; returns the exit status (0 ok, 2 bad usage, 1 error).
// Throws on I/O and format problems (the caller reports them).
int run_tag_commands(const TagCommands& commands, const std::string& executable);

}  // namespace evbatch::pipeline
