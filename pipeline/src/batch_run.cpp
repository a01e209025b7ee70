#include "evbatch/pipeline/batch_run.h"

#include <tbb/flow_graph.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>

#include "evbatch/eval/report.h"
#include "evbatch/eval/tables.h"
#include "evbatch/mesh/read_mesh.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/model_stage.h"
#include "evbatch/pipeline/pair_stage.h"
#include "evbatch/pipeline/skeleton_io.h"

namespace evbatch::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Progress on a terminal (one rewritten line), plain log lines otherwise; errors always.
class Progress {
 public:
  explicit Progress(bool quiet) : quiet_(quiet), tty_(::isatty(STDERR_FILENO) != 0) {}
  void log(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (quiet_) return;
    clear_bar();
    std::fprintf(stderr, "%s\n", line.c_str());
    draw_bar();
  }
  void error(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    clear_bar();
    std::fprintf(stderr, "error: %s\n", line.c_str());
    draw_bar();
  }
  void update(int models_done, int models, int pairs_done, int pairs) {
    std::lock_guard<std::mutex> lock(mutex_);
    models_done_ = models_done, models_ = models, pairs_done_ = pairs_done, pairs_ = pairs;
    if (quiet_) return;
    if (tty_) {
      draw_bar();
    } else if (pairs > 0 && (pairs_done == pairs || pairs_done % std::max(1, pairs / 10) == 0) &&
               pairs_done != last_logged_) {
      last_logged_ = pairs_done;
      std::fprintf(stderr, "progress: %d/%d models, %d/%d pairs\n", models_done, models, pairs_done,
                   pairs);
    }
  }
  void finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    clear_bar();
  }

 private:
  void clear_bar() {
    if (tty_ && bar_shown_) std::fprintf(stderr, "\r\033[K");
    bar_shown_ = false;
  }
  void draw_bar() {
    if (!tty_ || quiet_ || pairs_ + models_ == 0) return;
    const int width = 30;
    const double fraction = pairs_ > 0 ? static_cast<double>(pairs_done_) / pairs_ : 0.0;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r\033[K[%s%s] models %d/%d  pairs %d/%d", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), models_done_, models_, pairs_done_, pairs_);
    bar_shown_ = true;
  }
  std::mutex mutex_;
  bool quiet_, tty_;
  bool bar_shown_ = false;
  int models_done_ = 0, models_ = 0, pairs_done_ = 0, pairs_ = 0, last_logged_ = -1;
};

json ratio_json(std::optional<double> v) { return v ? json(*v) : json(nullptr); }

json counts_json(const eval::MatchCounts& c, long pairs) {
  return {{"precision", ratio_json(c.precision())},
          {"recall", ratio_json(c.recall())},
          {"strict_precision", ratio_json(c.strict_precision())},
          {"correct", c.correct},
          {"judged", c.judged},
          {"returned", c.returned},
          {"ground_truth", c.ground_truth},
          {"pairs", pairs}};
}

json model_record(const PreparedModel& m) {
  json record = {{"id", m.spec.id}, {"class", m.spec.model_class}, {"mesh", m.spec.mesh},
                 {"ok", m.ok}};
  if (!m.ok) {
    record["stage"] = m.failed_stage;
    record["reason"] = m.error;
    return record;
  }
  json extraction = m.extraction;
  extraction.erase("seconds");  // timings stay in summary.json and logs
  record["extraction"] = extraction;
  record["skeleton_cache_key"] = m.cache_key;
  record["raw_skeleton_nodes"] = m.raw_skeleton.node_count();
  const SimplifySkeletonResult& s = m.simplified;
  record["simplification"] = {{"junctions_before", s.junctions_before},
                              {"terminals_before", s.terminals_before},
                              {"junctions_after", s.junctions_after},
                              {"terminals_after", s.terminals_after},
                              {"branches_pruned", s.branches_pruned},
                              {"junctions_merged", s.junctions_merged},
                              {"components_before", s.components_before}};
  record["features"] = m.features.size();
  record["junctions"] = m.features.junction_count;
  record["mds"] = {{"iterations", m.mds.iterations},
                   {"converged", m.mds.converged},
                   {"initial_stress", m.mds.initial_stress},
                   {"final_stress", m.mds.final_stress}};
  record["ground_truth"] = m.has_ground_truth;
  int labelled = 0;
  for (const std::string& l : m.labels) labelled += l.empty() ? 0 : 1;
  record["labelled_features"] = labelled;
  return record;
}

std::string class_key(const std::string& a, const std::string& b) {
  return a < b ? a + "|" + b : b + "|" + a;
}

}  // namespace

RunReport run_batch(const RunConfig& config, const RunOptions& options) {
  const auto run_start = std::chrono::steady_clock::now();
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  Progress progress(options.quiet);
  RunReport report;
  const fs::path out_dir(config.output_dir);
  const fs::path summary_path = out_dir / "summary.json";
  report.summary_path = summary_path.string();

  // A previous summary must not make a partial run look complete.
  fs::create_directories(out_dir);
  fs::remove(summary_path);
  if (!options.resume) {
    for (const char* sub : {"pairs", "tables", "skeletons"}) fs::remove_all(out_dir / sub);
  } else {
    // A killed run can leave write_file_atomic's temporaries ("<file>.tmp.<pid>.<n>") behind.
    std::vector<fs::path> stale;
    for (const auto& entry : fs::recursive_directory_iterator(out_dir)) {
      if (entry.is_regular_file() &&
          entry.path().filename().string().find(".tmp.") != std::string::npos) {
        stale.push_back(entry.path());
      }
    }
    for (const fs::path& path : stale) fs::remove(path);
  }
  fs::create_directories(out_dir / "pairs");
  fs::create_directories(out_dir / "skeletons");

  const SkeletonCache cache(config.cache_dir);
  ModelStageContext context{&config, &cache, options.executable,
                            (fs::path(config.cache_dir) / "tmp").string()};
  const int model_count = static_cast<int>(config.models.size());
  const std::vector<std::pair<int, int>> pairs = select_pairs(config);
  const int pair_count = static_cast<int>(pairs.size());
  report.models = model_count;
  report.pairs = pair_count;
  progress.log("evbatch: " + config.name + ": " + std::to_string(model_count) + " models, " +
               std::to_string(pair_count) + " pairs, " + std::to_string(threads) + " threads");

  // pairs_of[m]: the pairs that wait for model m.
  std::vector<std::vector<int>> pairs_of(model_count);
  for (int k = 0; k < pair_count; ++k) {
    pairs_of[pairs[k].first].push_back(k);
    pairs_of[pairs[k].second].push_back(k);
  }
  std::vector<PreparedModel> models(model_count);
  std::vector<char> model_done(model_count, 0);
  int models_done = 0, pairs_done = 0;

  std::vector<eval::ScoredPair> scored;
  std::map<int, eval::LevelStats> level_totals;
  double match_seconds = 0.0;
  std::int64_t electors_total = 0;
  int truncated_pairs = 0;
  json failed_pairs = json::array();

  using tbb::flow::unlimited;
  using tbb::flow::serial;
  tbb::flow::graph graph;
  int next_model = 0;
  tbb::flow::input_node<int> model_source(graph, [&](tbb::flow_control& control) -> int {
    if (next_model >= model_count) {
      control.stop();
      return 0;
    }
    return next_model++;
  });
  tbb::flow::function_node<int, int> prepare(graph, unlimited, [&](int m) {
    models[m] = prepare_model(config.models[m], context);
    return m;
  });
  using ReadyNode = tbb::flow::multifunction_node<int, std::tuple<int>>;
  ReadyNode on_model_ready(graph, serial, [&](int m, ReadyNode::output_ports_type& ports) {
    const PreparedModel& model = models[m];
    if (model.cache_problem.size()) progress.error(model.cache_problem + " (recomputed)");
    if (!model.ok) {
      progress.error(model.spec.id + ": " + model.failed_stage + ": " + model.error);
    } else {
      progress.log("model " + model.spec.id + ": " + std::to_string(model.features.size()) +
                   " features (" + std::to_string(model.features.junction_count) + " junctions)" +
                   (model.cache_hit ? ", cached skeleton" : ", extracted"));
    }
    model_done[m] = 1;
    ++models_done;
    progress.update(models_done, model_count, pairs_done, pair_count);
    for (int k : pairs_of[m]) {
      if (model_done[pairs[k].first] && model_done[pairs[k].second]) std::get<0>(ports).try_put(k);
    }
  });
  std::atomic<bool> pairs_started{false};
  std::chrono::steady_clock::time_point first_pair_start, last_pair_end;
  std::mutex pair_clock_mutex;
  tbb::flow::function_node<int, PairOutcome> match(graph, unlimited, [&](int k) {
    {
      std::lock_guard<std::mutex> lock(pair_clock_mutex);
      if (!pairs_started.exchange(true)) first_pair_start = std::chrono::steady_clock::now();
    }
    const PreparedModel& a = models[pairs[k].first];
    const PreparedModel& b = models[pairs[k].second];
    const std::string path = (out_dir / "pairs" / pair_file_name(a.spec.id, b.spec.id)).string();
    PairOutcome outcome;
    if (options.resume && a.ok && b.ok &&
        load_pair_outcome(path, pair_fingerprint(a, b, config), k, outcome)) {
      outcome.match_seconds = -1.0;  // marks a resumed pair
      return outcome;
    }
    return match_pair(k, a, b, config);
  });
  tbb::flow::sequencer_node<PairOutcome> in_order(
      graph, [](const PairOutcome& o) { return static_cast<std::size_t>(o.sequence); });
  tbb::flow::function_node<PairOutcome> writer(graph, serial, [&](const PairOutcome& o) {
    ++pairs_done;
    last_pair_end = std::chrono::steady_clock::now();
    if (!o.ok) {
      failed_pairs.push_back({{"a", o.a}, {"b", o.b}, {"reason", o.error}});
    } else {
      if (o.match_seconds < 0) {
        ++report.pairs_resumed;
      } else {
        write_file_atomic((out_dir / "pairs" / pair_file_name(o.a, o.b)).string(), o.pair_json);
        match_seconds += o.match_seconds;
      }
      ++report.pairs_matched;
      electors_total += o.electors;
      truncated_pairs += o.truncated ? 1 : 0;
      if (o.scored) scored.push_back(o.scored_pair);
      for (const eval::LevelStats& l : o.levels) {
        eval::LevelStats& total = level_totals[l.level];
        total.level = l.level;
        total.tree_nodes += l.tree_nodes;
        total.pairs_in_sets += l.pairs_in_sets;
        total.correct_pairs_in_sets += l.correct_pairs_in_sets;
      }
    }
    progress.update(models_done, model_count, pairs_done, pair_count);
  });
  tbb::flow::make_edge(model_source, prepare);
  tbb::flow::make_edge(prepare, on_model_ready);
  tbb::flow::make_edge(tbb::flow::output_port<0>(on_model_ready), match);
  tbb::flow::make_edge(match, in_order);
  tbb::flow::make_edge(in_order, writer);
  model_source.activate();
  graph.wait_for_all();
  progress.finish();

  // Per-model records and skeleton exports (deterministic; no timings).
  json model_records = json::array();
  json failed_models = json::array();
  double extraction_seconds = 0.0, feature_seconds = 0.0;
  for (const PreparedModel& m : models) {
    model_records.push_back(model_record(m));
    if (!m.ok) {
      ++report.failed_models;
      failed_models.push_back({{"id", m.spec.id}, {"stage", m.failed_stage}, {"reason", m.error}});
      continue;
    }
    report.extractions += m.extracted ? 1 : 0;
    report.cache_hits += m.cache_hit ? 1 : 0;
    extraction_seconds += m.extraction_seconds;
    feature_seconds += m.feature_seconds;
    FeatureNodes nodes;
    nodes.skeletal_index = m.features.skeletal_index;
    nodes.kind = m.features.kind;
    nodes.junction_count = m.features.junction_count;
    const fs::path base = out_dir / "skeletons" / m.spec.id;
    json skeleton = {{"id", m.spec.id},
                     {"skeleton", skeleton_to_json(m.simplified.skeleton)},
                     {"features", feature_graph_to_json(m.simplified.skeleton, nodes)},
                     {"labels", m.labels}};
    write_file_atomic(base.string() + ".json", skeleton.dump() + "\n");
    write_file_atomic(base.string() + ".obj", skeleton_to_obj(m.simplified.skeleton, &nodes));
  }
  write_file_atomic((out_dir / "models.json").string(), model_records.dump(1) + "\n");

  // Tables (deterministic).
  std::vector<std::string> ids;
  for (const ModelSpec& m : config.models) ids.push_back(m.id);
  std::vector<std::string> methods = {"electors_voting"};
  if (config.matching.run_best_elector) methods.push_back("best_elector");
  if (config.matching.run_assignment) methods.push_back("assignment");
  std::vector<eval::LevelStats> levels;
  for (const auto& [level, stats] : level_totals) levels.push_back(stats);
  const fs::path tables = out_dir / "tables";
  write_file_atomic((tables / "methods.md").string(), eval::method_table_markdown(scored, methods));
  write_file_atomic((tables / "methods.csv").string(), eval::method_table_csv(scored, methods));
  write_file_atomic((tables / "classes.md").string(), eval::class_table_markdown(scored, methods));
  write_file_atomic((tables / "classes.csv").string(), eval::class_table_csv(scored, methods));
  write_file_atomic((tables / "levels.md").string(), eval::level_table_markdown(levels));
  write_file_atomic((tables / "levels.csv").string(), eval::level_table_csv(levels));
  write_file_atomic((tables / "pairs.csv").string(), eval::pair_matrix_csv(scored, ids, methods));
  for (const std::string& method : methods) {
    write_file_atomic((tables / ("pairs_" + method + ".md")).string(),
                      eval::pair_matrix_markdown(scored, ids, method));
  }

  // summary.json last: its presence means the run completed.
  json by_method = json::object();
  for (const std::string& method : methods) {
    const eval::PooledCounts pooled = eval::pool_counts(scored, method);
    by_method[method] = counts_json(pooled.counts, pooled.pairs);
  }
  std::map<std::string, std::map<std::string, eval::MatchCounts>> class_counts;
  std::map<std::string, long> class_pairs;
  for (const eval::ScoredPair& s : scored) {
    const std::string key = class_key(s.class_a, s.class_b);
    ++class_pairs[key];
    for (const auto& [method, counts] : s.by_method) class_counts[key][method] += counts;
  }
  json classes = json::object();
  for (const auto& [key, per_method] : class_counts) {
    for (const auto& [method, counts] : per_method) classes[key][method] = counts_json(counts, class_pairs[key]);
  }
  const eval::PooledCounts main_counts = eval::pool_counts(scored, "electors_voting");
  json summary = counts_json(main_counts.counts, main_counts.pairs);
  summary["name"] = config.name;
  summary["scored_pairs"] = main_counts.pairs;
  summary["pairs"] = pair_count;
  summary["pairs_matched"] = report.pairs_matched;
  summary["pairs_resumed"] = report.pairs_resumed;
  summary["failed_pairs"] = failed_pairs;
  summary["models"] = model_count;
  summary["failed_models"] = failed_models;
  summary["methods"] = by_method;
  summary["classes"] = classes;
  summary["extractions"] = report.extractions;
  summary["cache_hits"] = report.cache_hits;
  summary["electors"] = electors_total;
  summary["truncated_pairs"] = truncated_pairs;
  summary["threads"] = threads;
  summary["timings_seconds"] = {{"total", seconds_since(run_start)},
                                {"extraction", extraction_seconds},
                                {"features", feature_seconds},
                                {"matching", match_seconds},
                                {"pairs_stage_wall",
                                 pairs_started ? std::chrono::duration<double>(last_pair_end -
                                                                               first_pair_start)
                                                     .count()
                                               : 0.0}};
  const double pairs_wall = summary["timings_seconds"]["pairs_stage_wall"].get<double>();
  summary["timings_seconds"]["pairs_per_second"] =
      pairs_wall > 0 ? json((report.pairs_matched - report.pairs_resumed) / pairs_wall) : json(nullptr);
  summary["options"] = {{"skeleton", options_to_json(config.skeleton)},
                        {"matching", options_to_json(config.matching)},
                        {"eval", options_to_json(config.eval)}};
  write_file_atomic(summary_path.string(), summary.dump(2) + "\n");

  // The HTML report reads the files written above; a report problem does not fail the run.
  std::map<std::string, std::string> mesh_paths;
  for (const ModelSpec& m : config.models) mesh_paths[m.id] = m.mesh;
  try {
    const eval::ReportResult html = eval::write_html_report(
        config.output_dir, [&](const std::string& id) -> std::optional<eval::ReportMesh> {
          mesh::TriangleMesh mesh = mesh::read_mesh(mesh_paths.at(id));
          return eval::ReportMesh{std::move(mesh.vertices), std::move(mesh.triangles)};
        });
    progress.log("report: " + html.index_path);
  } catch (const std::exception& e) {
    progress.error(std::string("report: ") + e.what());
  }

  auto show = [](std::optional<double> v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3f", v.value_or(0.0));
    return v ? std::string(buffer) : std::string("-");
  };
  progress.log("done: " + std::to_string(report.pairs_matched) + "/" + std::to_string(pair_count) +
               " pairs, precision " + show(main_counts.counts.precision()) + ", recall " +
               show(main_counts.counts.recall()) + "; " + std::to_string(report.failed_models) +
               " failed models; " + summary_path.string());
  report.exit_code = (model_count > 0 && report.failed_models == model_count) ? 3 : 0;
  return report;
}

}  // namespace evbatch::pipeline
