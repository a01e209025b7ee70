// evbatch tag: the paper's §7 tagging, of a new mesh from a training set, or leave-one-out over a
// finished run (docs/applications.md).
#include <tbb/parallel_for.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "commands.h"
#include "evbatch/core/match_feature_graphs.h"
#include "evbatch/eval/method.h"
#include "evbatch/eval/tag_leave_one_out.h"
#include "evbatch/eval/tagging.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/run_files.h"

namespace evbatch::pipeline::commands {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json counts_json(const eval::TagCounts& c) {
  const long decided = c.correct + c.wrong;
  return {
      {"correct", c.correct},
      {"wrong", c.wrong},
      {"uncertain", c.uncertain},
      {"accuracy",
       c.total() > 0 ? json(static_cast<double>(c.correct) / c.total()) : json(nullptr)},
      {"precision", decided > 0 ? json(static_cast<double>(c.correct) / decided) : json(nullptr)}};
}

json score_json(const eval::TaggingScore& s) {
  json by_label = json::object();
  for (const auto& [label, counts] : s.by_label) by_label[label] = counts_json(counts);
  return {{"labelled", counts_json(s.labelled)},
          {"by_label", by_label},
          {"unlabelled_tagged", s.unlabelled_tagged},
          {"unlabelled_uncertain", s.unlabelled_uncertain}};
}

json feature_tag_json(const eval::FeatureTag& t) {
  json votes = json::array();
  for (const auto& [tag, n] : t.votes) votes.push_back({tag, n});
  return {{"tag", t.uncertain ? json(nullptr) : json(t.tag)},
          {"majority_votes", t.majority_votes},
          {"tagged_votes", t.tagged_votes},
          {"votes", votes}};
}

// The pairs a pairwise method returned.
const std::vector<MatchedPair>& method_pairs(const MatchResult& r, eval::Method method) {
  switch (method) {
    case eval::Method::kBestElector: return r.best_elector;
    case eval::Method::kAssignment: return r.assignment.pairs;
    default: return r.electors_voting.pairs;
  }
}

// ---- evbatch tag MESH --config TRAINING.json ------------------------------------------------

int run_tag_mesh(const TagCommand& args, eval::Method method, const std::string& executable) {
  if (args.config.empty()) throw UsageError("tag MESH needs --config TRAINING.json (the training set)");
  RunConfig config = load_config(args.config);
  const std::set<std::string> excluded(args.exclude.begin(), args.exclude.end());
  std::vector<ModelSpec> training;
  for (const ModelSpec& m : config.models) {
    if (excluded.count(m.id) || m.landmarks.empty()) continue;  // no landmarks: no tags
    if (!args.model_class.empty() && m.model_class != args.model_class) continue;
    training.push_back(m);
  }
  if (training.empty()) {
    throw UsageError(args.config + ": no training model with landmarks" +
                     (args.model_class.empty() ? "" : " in class '" + args.model_class + "'"));
  }
  const CacheAccess cache = open_cache(config.cache_dir, config.skeleton.extraction_timeout_seconds);
  if (!cache.warning.empty()) std::fprintf(stderr, "warning: %s\n", cache.warning.c_str());
  const ModelStageContext context{&config, cache.cache.get(), executable, cache.scratch_dir};
  ModelSpec query_spec;
  query_spec.id = fs::path(args.mesh).stem().string();
  query_spec.mesh = fs::absolute(args.mesh).lexically_normal().string();
  if (!args.landmarks.empty()) query_spec.landmarks = fs::absolute(args.landmarks).string();
  query_spec.model_class = args.model_class;

  // The new model and every training model, in parallel (cache hits are fast).
  std::vector<PreparedModel> models(training.size() + 1);
  tbb::parallel_for(std::size_t{0}, models.size(), [&](std::size_t i) {
    models[i] = prepare_model(i == 0 ? query_spec : training[i - 1], context);
  });
  const PreparedModel& query = models[0];
  if (!query.ok) throw std::runtime_error(query.error);
  std::vector<std::vector<std::string>> answers(training.size());
  std::vector<int> usable(training.size(), 0);
  tbb::parallel_for(std::size_t{0}, training.size(), [&](std::size_t t) {
    const PreparedModel& train = models[t + 1];
    if (!train.ok) return;
    const MatchResult r = match_feature_graphs(query.features, train.features, config.matching);
    std::vector<std::string> row(query.features.size());
    for (const MatchedPair& m : method_pairs(r, method)) row[m.p] = train.labels[m.q];
    answers[t] = std::move(row);
    usable[t] = 1;
  });
  std::vector<std::vector<std::string>> rows;
  json training_ids = json::array(), failed = json::array();
  for (std::size_t t = 0; t < training.size(); ++t) {
    if (usable[t]) {
      rows.push_back(answers[t]);
      training_ids.push_back(training[t].id);
    } else {
      failed.push_back({{"id", training[t].id}, {"reason", models[t + 1].error}});
    }
  }
  eval::TaggingOptions options;
  options.min_majority_fraction = args.min_majority_fraction;
  const eval::TaggingResult tags = eval::tag_features(query.features.size(), rows, options);

  json features = json::array();
  std::printf("%s: %d features, %zu training models\n", args.mesh.c_str(), query.features.size(),
              rows.size());
  for (int f = 0; f < query.features.size(); ++f) {
    const auto p = query.features.position.col(f);
    json entry = {{"index", f},
                  {"kind", feature_kind_name(query.features.kind[f])},
                  {"node", query.features.skeletal_index[f]},
                  {"position", {p.x(), p.y(), p.z()}}};
    entry.update(feature_tag_json(tags.features[f]));
    if (query.has_ground_truth) entry["label"] = query.labels[f];
    features.push_back(entry);
    std::printf("  %2d %-8s %-22s %d/%zu\n", f, feature_kind_name(query.features.kind[f]),
                tags.features[f].uncertain ? "(uncertain)" : tags.features[f].tag.c_str(),
                tags.features[f].majority_votes, rows.size());
  }
  json out = {{"format", "evbatch.tagging"},
              {"version", 1},
              {"mesh", query_spec.mesh},
              {"method", eval::name(method)},
              {"min_majority_fraction", args.min_majority_fraction},
              {"training", training_ids},
              {"failed_training", failed},
              {"tagged", tags.tagged},
              {"uncertain", tags.uncertain},
              {"ties", tags.ties},
              {"features", features}};
  if (query.has_ground_truth) {
    const eval::TaggingScore score = eval::score_tagging(tags, query.labels);
    out["score"] = score_json(score);
    std::printf("%s", eval::tagging_table_markdown(score).c_str());
  }
  if (!args.out.empty()) write_file_atomic(args.out, out.dump(1) + "\n");
  return 0;
}

// ---- evbatch tag --leave-one-out --run DIR ----------------------------------------------------

int run_leave_one_out(const TagCommand& args, eval::Method method) {
  std::string run_dir = args.run_dir;
  if (run_dir.empty()) {
    if (args.config.empty()) throw UsageError("tag --leave-one-out needs --run OUTPUT_DIR or --config");
    run_dir = load_config(args.config).output_dir;
  }
  const fs::path pairs_dir = fs::path(run_dir) / "pairs";
  if (!fs::is_directory(pairs_dir)) {
    throw UsageError("--run " + run_dir + ": " + pairs_dir.string() +
                     " is not a folder (is this a finished run? A run of more models than "
                     "outputs.pair_files_max_models writes no pair files)");
  }
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(pairs_dir)) {
    if (entry.path().extension() == ".json") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  std::map<std::string, eval::LeaveOneOutModel> models;
  // Models without any pair (a class of one) are listed too: all their features stay uncertain.
  const fs::path models_file = fs::path(run_dir) / "models.json";
  if (fs::exists(models_file)) {
    for (const eval::ModelRecord& record : read_models_file(models_file.string())) {
      if (!record.ok) continue;
      const fs::path skeleton_file = fs::path(run_dir) / "skeletons" / (record.id + ".json");
      if (!fs::exists(skeleton_file)) continue;
      eval::LeaveOneOutModel& m = models[record.id];
      m.id = record.id;
      m.model_class = record.model_class;
      m.labels = read_json_file(skeleton_file.string()).at("labels").get<std::vector<std::string>>();
    }
  }
  int used_pairs = 0, skipped_class = 0;
  for (const fs::path& file : files) {
    const eval::PairFile pair = read_pair_file(file.string());
    for (const eval::PairSide* side : {&pair.a, &pair.b}) {
      eval::LeaveOneOutModel& m = models[side->id];
      if (m.id.empty()) {
        m.id = side->id;
        m.model_class = side->model_class;
        m.labels = side->labels();
      }
    }
    if (args.within_class && pair.a.model_class != pair.b.model_class) {
      ++skipped_class;
      continue;
    }
    const eval::PairMethodResult* result = pair.method(method);
    if (result == nullptr) {
      throw std::runtime_error(file.string() + ": no results for method '" + eval::name(method) + "'");
    }
    std::vector<std::pair<int, int>> returned;
    for (const eval::PairMatch& m : result->pairs) returned.emplace_back(m.p, m.q);
    try {
      eval::add_pair_answers(models[pair.a.id], models[pair.b.id], returned);
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(file.string() + ": " + e.what());
    }
    ++used_pairs;
  }
  if (models.empty()) throw std::runtime_error(pairs_dir.string() + ": no pair files");

  eval::TaggingOptions options;
  options.min_majority_fraction = args.min_majority_fraction;
  const eval::LeaveOneOutResult result = eval::tag_leave_one_out(models, options);
  json model_list = json::array();
  for (const eval::LeaveOneOutEntry& e : result.models) {
    json features = json::array();
    for (std::size_t f = 0; f < e.model->labels.size(); ++f) {
      json entry = {{"index", f}, {"label", e.model->labels[f]}};
      entry.update(feature_tag_json(e.tags.features[f]));
      features.push_back(entry);
    }
    model_list.push_back({{"id", e.model->id},
                          {"class", e.model->model_class},
                          {"training", e.training},
                          {"tagged", e.tags.tagged},
                          {"uncertain", e.tags.uncertain},
                          {"ties", e.tags.ties},
                          {"score", score_json(e.score)},
                          {"features", features}});
  }
  json classes = json::object();
  for (const auto& [name, score] : result.by_class) classes[name] = score_json(score);
  const json summary = {{"format", "evbatch.tagging_leave_one_out"},
                        {"version", 1},
                        {"method", eval::name(method)},
                        {"within_class", args.within_class},
                        {"min_majority_fraction", args.min_majority_fraction},
                        {"pair_files", static_cast<int>(files.size())},
                        {"pairs_used", used_pairs},
                        {"pairs_skipped_other_class", skipped_class},
                        {"overall", score_json(result.overall)},
                        {"classes", classes},
                        {"models", model_list}};
  const fs::path out_dir = args.out.empty() ? fs::path(run_dir) / "tagging" : fs::path(args.out);
  const std::string tags_md = eval::tagging_table_markdown(result.overall);
  const std::string class_table = eval::leave_one_out_classes_markdown(result);
  write_file_atomic((out_dir / "summary.json").string(), summary.dump(1) + "\n");
  write_file_atomic((out_dir / "tags.md").string(), tags_md);
  write_file_atomic((out_dir / "models.md").string(), eval::leave_one_out_models_markdown(result));
  write_file_atomic((out_dir / "classes.md").string(), class_table);
  std::printf("leave-one-out tagging (%s, %d pairs, %zu models%s)\n%s\n%s\nwritten to %s\n",
              eval::name(method), used_pairs, models.size(), args.within_class ? ", within class" : "",
              tags_md.c_str(), class_table.c_str(), out_dir.string().c_str());
  return 0;
}

}  // namespace

void add_tag(CLI::App& app, TagCommand& a) {
  a.app = app.add_subcommand(
      "tag",
      "tag a mesh's feature nodes from a tagged training set (§7), or leave-one-out on a run");
  CLI::App* tag = a.app;
  tag->add_option("mesh", a.mesh, "the mesh to tag")->check(CLI::ExistingFile);
  tag->add_option("--config", a.config, "training set: a run config whose models have landmarks")
      ->check(CLI::ExistingFile);
  tag->add_option("--run", a.run_dir, "leave-one-out: a finished run's output folder")
      ->check(CLI::ExistingDirectory);
  tag->add_option("--out", a.out,
                  "tag: write JSON here; leave-one-out: output folder (default RUN/tagging)");
  tag->add_option("--class", a.model_class, "tag: train only on models of this class");
  tag->add_option("--exclude", a.exclude, "tag: leave these training model ids out");
  tag->add_option("--landmarks", a.landmarks, "tag: the mesh's landmarks, to score the tags")
      ->check(CLI::ExistingFile);
  tag->add_option("--method", a.method, "electors_voting (default), best_elector or assignment")
      ->check(CLI::IsMember(pairwise_method_names()));
  tag->add_option("--min-majority", a.min_majority_fraction,
                  "majority needed, as a fraction of the training-set size (default 0.5)")
      ->check(CLI::Range(0.0, 1.0));
  tag->add_flag("--leave-one-out", a.leave_one_out, "tag every model of --run from all the others");
  tag->add_flag("--within-class", a.within_class, "leave-one-out: train only on same-class models");
}

int run_tag(const TagCommand& a, const std::string& executable) {
  const eval::Method method = eval::method_from_name(a.method).value_or(eval::Method::kElectorsVoting);
  if (a.leave_one_out) {
    if (!a.mesh.empty()) throw UsageError("tag --leave-one-out takes no MESH");
    return run_leave_one_out(a, method);
  }
  if (a.mesh.empty()) throw UsageError("tag needs MESH (or --leave-one-out --run DIR)");
  return run_tag_mesh(a, method, executable);
}

}  // namespace evbatch::pipeline::commands
