// evbatch compatible: the paper's §7 compatible tree skeletons of one matched pair of a run, as
// JSON and OBJ.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "evbatch/core/compatible_skeletons.h"
#include "evbatch/eval/method.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/run_files.h"
#include "evbatch/pipeline/skeleton_io.h"

namespace evbatch::pipeline::commands {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct RunSkeleton {
  SkeletonGraph skeleton;
  std::vector<int> feature_node;  // feature index -> skeletal node
  std::vector<std::string> labels;
};

RunSkeleton read_run_skeleton(const fs::path& file) {
  const json j = read_json_file(file.string());
  RunSkeleton out;
  out.skeleton = skeleton_from_json(j.at("skeleton"), file.string());
  for (const json& f : j.at("features").at("features")) out.feature_node.push_back(f.at("node"));
  if (j.contains("labels")) out.labels = j.at("labels").get<std::vector<std::string>>();
  out.labels.resize(out.feature_node.size());
  return out;
}

std::string paths_obj(const SkeletonGraph& g, const std::vector<CompatiblePath>& paths, bool side_a,
                      const std::string& title) {
  std::string out = "# evbatch compatible skeleton: " + title + "\n# " +
                    std::to_string(paths.size()) +
                    " paths; path i corresponds to path i of the other side's file\n";
  char line[128];
  for (const SkeletonNode& n : g.nodes) {
    std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", n.position.x(), n.position.y(),
                  n.position.z());
    out += line;
  }
  for (std::size_t i = 0; i < paths.size(); ++i) {
    out += "o path_" + std::to_string(i) + "\nl";
    for (const int v : side_a ? paths[i].nodes_a : paths[i].nodes_b)
      out += " " + std::to_string(v + 1);
    out += "\n";
  }
  return out;
}

}  // namespace

void add_compatible(CLI::App& app, CompatibleCommand& c) {
  c.app = app.add_subcommand(
      "compatible", "compatible tree skeletons of a matched pair of a run (§7), as JSON and OBJ");
  c.app->add_option("--run", c.run_dir, "a finished run's output folder")
      ->required()
      ->check(CLI::ExistingDirectory);
  c.app->add_option("--pair", c.pair, "the pair, A__B (a file name in RUN/pairs without .json)")
      ->required();
  c.app->add_option("--out", c.out, "output folder")->required();
  c.app->add_option("--method", c.method, "which returned pairs (default electors_voting)")
      ->check(CLI::IsMember(pairwise_method_names()));
  c.app->add_flag("--no-split", c.no_split, "keep whole shortest paths (may overlap)");
}

int run_compatible(const CompatibleCommand& c) {
  const fs::path run(c.run_dir);
  const fs::path pair_file = run / "pairs" / (c.pair + ".json");
  if (!fs::is_regular_file(pair_file)) {
    throw UsageError("--pair " + c.pair + ": " + pair_file.string() +
                     " does not exist (a run of more models than outputs.pair_files_max_models "
                     "writes no pair files)");
  }
  const eval::PairFile pair = read_pair_file(pair_file.string());
  const eval::Method method = eval::method_from_name(c.method).value_or(eval::Method::kElectorsVoting);
  const RunSkeleton a = read_run_skeleton(run / "skeletons" / (pair.a.id + ".json"));
  const RunSkeleton b = read_run_skeleton(run / "skeletons" / (pair.b.id + ".json"));
  const eval::PairMethodResult* result = pair.method(method);
  if (result == nullptr) {
    throw std::runtime_error(pair_file.string() + ": no results for method '" + c.method + "'");
  }
  std::vector<std::pair<int, int>> matches;
  json match_list = json::array();
  for (const eval::PairMatch& m : result->pairs) {
    const int p = m.p, q = m.q;
    if (p < 0 || p >= static_cast<int>(a.feature_node.size()) || q < 0 ||
        q >= static_cast<int>(b.feature_node.size())) {
      throw std::runtime_error(pair_file.string() + ": feature pair (" + std::to_string(p) + ", " +
                               std::to_string(q) + ") does not fit the skeleton files");
    }
    matches.emplace_back(a.feature_node[p], b.feature_node[q]);
    match_list.push_back({{"p", p},
                          {"q", q},
                          {"node_a", a.feature_node[p]},
                          {"node_b", b.feature_node[q]},
                          {"label_a", a.labels[p]},
                          {"label_b", b.labels[q]}});
  }
  CompatibleSkeletonsOptions options;
  options.split_overlaps = !c.no_split;
  const CompatibleSkeletonsResult r =
      build_compatible_skeletons(a.skeleton, b.skeleton, matches, options);

  auto end_json = [&](int match) -> json {
    if (match < 0) return nullptr;
    return {{"match", match}, {"p", match_list[match]["p"]}, {"q", match_list[match]["q"]}};
  };
  json paths = json::array();
  for (std::size_t i = 0; i < r.paths.size(); ++i) {
    const CompatiblePath& p = r.paths[i];
    paths.push_back({{"index", i},
                     {"nodes_a", p.nodes_a},
                     {"nodes_b", p.nodes_b},
                     {"length_a", p.length_a},
                     {"length_b", p.length_b},
                     {"start", end_json(p.match_start)},
                     {"end", end_json(p.match_end)},
                     {"kept_pairs", p.pairs}});
  }
  json kept = json::array();
  for (const auto& [i, j] : r.kept_pairs) kept.push_back({i, j});
  const json out = {{"format", "evbatch.compatible_skeletons"},
                    {"version", 1},
                    {"a", pair.a.id},
                    {"b", pair.b.id},
                    {"method", eval::name(method)},
                    {"split_overlaps", options.split_overlaps},
                    {"matches", match_list},
                    {"kept_pairs", kept},
                    {"dropped_pairs", r.dropped_pairs},
                    {"adjacent_only_a", r.adjacent_only_a},
                    {"adjacent_only_b", r.adjacent_only_b},
                    {"unreachable", r.unreachable},
                    {"branching_nodes_a", r.branching_nodes_a},
                    {"branching_nodes_b", r.branching_nodes_b},
                    {"paths", paths}};
  const fs::path out_dir(c.out);
  const std::string stem = c.pair + ".compatible";
  write_file_atomic((out_dir / (stem + ".json")).string(), out.dump(1) + "\n");
  write_file_atomic((out_dir / (stem + ".a.obj")).string(),
                    paths_obj(a.skeleton, r.paths, true, pair.a.id + " (A of " + c.pair + ")"));
  write_file_atomic((out_dir / (stem + ".b.obj")).string(),
                    paths_obj(b.skeleton, r.paths, false, pair.b.id + " (B of " + c.pair + ")"));
  std::printf("%s: %zu matches, %zu kept pairs, %zu dropped, %zu paths -> %s\n", c.pair.c_str(),
              matches.size(), r.kept_pairs.size(), r.dropped_pairs.size(), r.paths.size(),
              (out_dir / (stem + ".{json,a.obj,b.obj}")).string().c_str());
  return 0;
}

}  // namespace evbatch::pipeline::commands
