#include "evbatch/pipeline/batch_run.h"

#include <tbb/flow_graph.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <stdexcept>

#include "evbatch/eval/render_report.h"
#include "evbatch/eval/tables.h"
#include "evbatch/mesh/read_mesh.h"
#include "evbatch/pipeline/collection_stage.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/model_stage.h"
#include "evbatch/pipeline/output_dir.h"
#include "evbatch/pipeline/pair_stage.h"
#include "evbatch/pipeline/run_files.h"
#include "evbatch/pipeline/shard_plan.h"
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
  void warning(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    clear_bar();
    std::fprintf(stderr, "warning: %s\n", line.c_str());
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
    if (pairs_done > 0 && first_pair_done_ < 0) {
      first_pair_done_ = pairs_done;
      first_pair_time_ = std::chrono::steady_clock::now();
    }
    if (quiet_) return;
    if (tty_) {
      draw_bar();
    } else if (pairs > 0 && (pairs_done == pairs || pairs_done % std::max(1, pairs / 10) == 0) &&
               pairs_done != last_logged_) {
      last_logged_ = pairs_done;
      std::fprintf(stderr, "progress: %d/%d models, %d/%d pairs%s\n", models_done, models, pairs_done,
                   pairs, rate_text().c_str());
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
    std::fprintf(stderr, "\r\033[K[%s%s] models %d/%d  pairs %d/%d%s", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), models_done_, models_, pairs_done_, pairs_,
                 rate_text().c_str());
    bar_shown_ = true;
  }
  // ", 812 pairs/s, ETA 3m 05s": pairs finished since the first one over the time since then.
  std::string rate_text() const {
    if (first_pair_done_ < 0 || pairs_done_ <= first_pair_done_) return "";
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - first_pair_time_).count();
    if (!(seconds > 0.0)) return "";
    const double rate = (pairs_done_ - first_pair_done_) / seconds;
    const long left = std::lround((pairs_ - pairs_done_) / rate);
    char text[96];
    if (left >= 3600) {
      std::snprintf(text, sizeof text, ", %.0f pairs/s, ETA %ldh %02ldm", rate, left / 3600, left % 3600 / 60);
    } else {
      std::snprintf(text, sizeof text, ", %.0f pairs/s, ETA %ldm %02lds", rate, left / 60, left % 60);
    }
    return text;
  }
  std::mutex mutex_;
  bool quiet_, tty_;
  int first_pair_done_ = -1;
  std::chrono::steady_clock::time_point first_pair_time_;
  bool bar_shown_ = false;
  int models_done_ = 0, models_ = 0, pairs_done_ = 0, pairs_ = 0, last_logged_ = -1;
};

eval::ModelRecord model_record(const PreparedModel& m) {
  eval::ModelRecord record;
  record.id = m.spec.id;
  record.model_class = m.spec.model_class;
  record.mesh = m.spec.mesh;
  record.ok = m.ok;
  if (!m.ok) {
    record.stage = m.failed_stage;
    record.reason = m.error;
    return record;
  }
  record.extraction = m.extraction;
  record.extraction.erase("seconds");  // timings stay in summary.json and logs
  record.skeleton_cache_key = m.cache_key;
  record.raw_skeleton_nodes = m.raw_skeleton_nodes;
  const SimplifySkeletonResult& s = m.simplified;
  record.simplification = {s.junctions_before, s.terminals_before, s.junctions_after,
                           s.terminals_after,  s.branches_pruned,  s.junctions_merged,
                           s.clusters_collapsed, s.components_before, s.girdle_pairs_kept,
                           s.cycles_broken};
  record.features = m.features.size();
  record.junctions = m.features.junction_count;
  record.mds = {m.mds.iterations, m.mds.converged, m.mds.initial_stress, m.mds.final_stress};
  record.ground_truth = m.has_ground_truth;
  for (const std::string& l : m.labels) record.labelled_features += l.empty() ? 0 : 1;
  record.landmarks = m.landmark_count;
  if (m.landmark_count > 0) {
    record.coverage = static_cast<double>(record.labelled_features) / m.landmark_count;
  }
  return record;
}

ModelExports model_exports(const PreparedModel& m) {
  ModelExports out;
  const FeatureNodes nodes = m.features.feature_nodes();
  const json skeleton = {{"id", m.spec.id},
                         {"skeleton", skeleton_to_json(m.simplified.skeleton)},
                         {"features", feature_graph_to_json(m.simplified.skeleton, nodes)},
                         {"labels", m.labels}};
  out.skeleton_json = skeleton.dump() + "\n";
  out.skeleton_obj = skeleton_to_obj(m.simplified.skeleton, &nodes);
  json display = json::parse(m.display_mesh);
  display["id"] = m.spec.id;
  display["landmarks"] = m.landmark_points;
  out.display_json = display.dump() + "\n";
  return out;
}

// `m` must outlive the result's `exports`.
ModelOutputs model_outputs(const PreparedModel& m) {
  ModelOutputs out;
  out.id = m.spec.id;
  out.record = model_record(m);
  out.ok = m.ok;
  out.failed_stage = m.failed_stage;
  out.error = m.error;
  if (m.ok) out.exports = [&m] { return model_exports(m); };
  return out;
}

// The files of a run's or a shard's folder that name models: models.json, skeletons/<id>.*.
std::set<std::string> model_export_names(const std::vector<std::string>& ids) {
  std::set<std::string> names = {"models.json"};
  for (const std::string& id : ids) {
    for (const auto& [suffix, field] : kModelExportFiles) names.insert("skeletons/" + id + suffix);
  }
  return names;
}

// models.json and skeletons/<id>.*: the same files in a run's and in a shard's folder.
// Adds what it wrote to `written`.
void write_model_exports(const fs::path& out_dir, const std::vector<ModelOutputs>& models,
                         std::set<std::string>& written) {
  std::vector<eval::ModelRecord> records;
  for (const ModelOutputs& m : models) {
    records.push_back(m.record);
    if (!m.ok) continue;
    const std::string base = "skeletons/" + m.id;
    const ModelExports exports = m.exports();
    for (const auto& [suffix, field] : kModelExportFiles) {
      write_file_atomic((out_dir / (base + suffix)).string(), exports.*field);
      written.insert(base + suffix);
    }
  }
  write_models_file((out_dir / "models.json").string(), records);
  written.insert("models.json");
}

// Moves the report from its staging folder into report/, file by file (a user's files in report/
// stay), after listing the files in the marker. The staging folder is evbatch's own.
void publish_report(OutputDir& dir, const fs::path& staging, const eval::ReportResult& html,
                    std::set<std::string>& written) {
  const fs::path root(dir.path());
  std::set<std::string> names;
  for (const auto& [f, bytes] : html.files) names.insert("report/" + f);
  dir.record(names);
  for (const auto& [f, bytes] : html.files) {
    const fs::path target = root / "report" / f;
    std::error_code error;
    fs::create_directories(target.parent_path(), error);
    fs::rename(staging / f, target, error);
    if (error) throw std::runtime_error(target.string() + ": cannot move the report page into place: " + error.message());
    written.insert("report/" + f);
  }
  std::error_code error;
  fs::remove_all(staging, error);
}

// The flow graph over a subset of the run: `model_indices` are prepared, `pair_indices` (into
// `all_pairs`) matched into `db`, pair files written to <out_dir>/pairs when `pair_files`.
// A resumed run reuses a pair whose inputs are unchanged: from its pair file when the run writes
// pair files, else from the pairs `db` stored from the interrupted run (ResultsDb::reopen).
struct PairExecution {
  std::vector<PreparedModel> models;  // by config index; only model_indices are prepared
  PairTotals totals;
  double pairs_stage_wall = 0.0;
};

PairExecution execute_pairs(const RunConfig& config, const RunOptions& options,
                            const CacheAccess& cache, const std::vector<int>& model_indices,
                            const std::vector<std::pair<int, int>>& all_pairs,
                            const std::vector<int>& pair_indices, const fs::path& out_dir,
                            bool pair_files, ResultsDb& db, Progress& progress) {
  ModelStageContext context{&config, cache.cache.get(), options.executable, cache.scratch_dir};
  const int model_count = static_cast<int>(model_indices.size());
  const int pair_count = static_cast<int>(pair_indices.size());
  PairExecution run;
  run.models.resize(config.models.size());

  // pairs_of[m]: the pairs (positions in pair_indices) that wait for model m.
  std::vector<std::vector<int>> pairs_of(config.models.size());
  for (int s = 0; s < pair_count; ++s) {
    pairs_of[all_pairs[pair_indices[s]].first].push_back(s);
    pairs_of[all_pairs[pair_indices[s]].second].push_back(s);
  }
  auto pair_at = [&](int s) { return all_pairs[pair_indices[s]]; };
  // The database's stored pairs (positions in stored_pairs()) by model ids; read-only while the
  // graph runs.
  std::map<std::pair<std::string, std::string>, int> stored;
  for (int k = 0; k < static_cast<int>(db.stored_pairs().size()); ++k) {
    stored.emplace(std::make_pair(db.stored_pairs()[k].a, db.stored_pairs()[k].b), k);
  }
  auto stored_of = [&](const std::string& a, const std::string& b) {
    const auto it = stored.find({a, b});
    return it == stored.end() ? -1 : it->second;
  };
  std::vector<char> model_done(config.models.size(), 0);
  int models_done = 0, pairs_done = 0;
  std::atomic<int> pairs_ready{0};  // pairs sent to the matchers so far

  using tbb::flow::unlimited;
  using tbb::flow::serial;
  tbb::flow::graph graph;
  int next_model = 0;
  tbb::flow::input_node<int> model_source(graph, [&](tbb::flow_control& control) -> int {
    if (next_model >= model_count) {
      control.stop();
      return 0;
    }
    return model_indices[next_model++];
  });
  tbb::flow::function_node<int, int> prepare(graph, unlimited, [&](int m) {
    run.models[m] = prepare_model(config.models[m], context);
    return m;
  });
  using ReadyNode = tbb::flow::multifunction_node<int, std::tuple<int>>;
  ReadyNode on_model_ready(graph, serial, [&](int m, ReadyNode::output_ports_type& ports) {
    const PreparedModel& model = run.models[m];
    if (model.cache_problem.size()) progress.warning(model.cache_problem);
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
    for (int s : pairs_of[m]) {
      if (model_done[pair_at(s).first] && model_done[pair_at(s).second]) {
        ++pairs_ready;
        std::get<0>(ports).try_put(s);
      }
    }
  });
  std::once_flag pairs_started;
  std::chrono::steady_clock::time_point first_pair_start, last_pair_end;
  // Pairs whose models are ready run before models still waiting to be prepared, so results
  // (and progress) stream out during the run instead of all at its end, and fewer pair results
  // wait in memory.
  constexpr tbb::flow::node_priority_t kPairPriority = 1;
  tbb::flow::function_node<int, PairOutcome> match(graph, unlimited, [&](int s) {
    std::call_once(pairs_started, [&] { first_pair_start = std::chrono::steady_clock::now(); });
    const PreparedModel& a = run.models[pair_at(s).first];
    const PreparedModel& b = run.models[pair_at(s).second];
    const std::string path = (out_dir / "pairs" / pair_file_name(a.spec.id, b.spec.id)).string();
    PairOutcome outcome;
    int kept = -1;
    if (options.resume && a.ok && b.ok && !pair_files) {
      kept = stored_of(a.spec.id, b.spec.id);
      if (kept >= 0) {
        const ResultsDb::StoredPair& p = db.stored_pairs()[kept];
        if (!p.ok || p.fingerprint != pair_fingerprint(a, b, config)) kept = -1;
      }
    }
    if (kept >= 0) {
      // Its results are read from the database by the store.
      outcome.sequence = s;
      outcome.ok = true;
      outcome.stored = kept;
      outcome.match_seconds = -1.0;  // marks a resumed pair
    } else if (options.resume && a.ok && b.ok && pair_files &&
               load_pair_outcome(path, pair_fingerprint(a, b, config), s, outcome)) {
      outcome.match_seconds = -1.0;  // marks a resumed pair
    } else {
      outcome = match_pair(s, a, b, config);
      // Written here, in parallel (every name is already in the marker).
      if (outcome.ok && pair_files) write_pair_file(path, *outcome.file);
    }
    return outcome;
  }, kPairPriority);
  // Results reach the database as they come: its content, and so its final bytes, do not depend
  // on the order. Nothing waits for an earlier pair (whose model may still be being extracted),
  // so the results in memory are the pairs being matched and waiting to be stored.
  tbb::flow::function_node<PairOutcome, tbb::flow::continue_msg> store(graph, serial, [&](PairOutcome o) {
    const int index = pair_indices[o.sequence];
    if (o.stored >= 0) {
      db.keep_pair(o.stored, index);
    } else {
      if (const int old = stored_of(o.a, o.b); old >= 0) db.drop_pair(old);
      if (o.ok) {
        db.add_pair(index, *o.file);
      } else {
        db.add_failed_pair(index, o.a, o.b, o.error);
      }
    }
    o.file.reset();
    ++pairs_done;
    // Caught up with the matchers (say, waiting for an extraction): what is written is committed.
    if (pairs_done == pairs_ready.load()) db.flush();
    last_pair_end = std::chrono::steady_clock::now();
    run.totals.add(o);
    progress.update(models_done, model_count, pairs_done, pair_count);
    return tbb::flow::continue_msg{};
  });
  // At most `window` pairs, 8 per thread the run may use (the arena's concurrency capped by
  // --threads' global_control), are matched or wait for the store at a time: the store is serial
  // (and can be slower than the matchers), and a waiting result holds its pair file. Ready pairs
  // beyond the window wait as indices.
  const std::size_t threads = std::min<std::size_t>(
      static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  const std::size_t window = 8 * std::max<std::size_t>(threads, 1);
  tbb::flow::queue_node<int> ready_pairs(graph);
  tbb::flow::limiter_node<int> admit(graph, window);
  tbb::flow::make_edge(model_source, prepare);
  tbb::flow::make_edge(prepare, on_model_ready);
  tbb::flow::make_edge(tbb::flow::output_port<0>(on_model_ready), ready_pairs);
  tbb::flow::make_edge(ready_pairs, admit);
  tbb::flow::make_edge(admit, match);
  tbb::flow::make_edge(match, store);
  tbb::flow::make_edge(store, admit.decrementer());
  model_source.activate();
  graph.wait_for_all();
  progress.finish();
  if (first_pair_start != std::chrono::steady_clock::time_point{}) {
    run.pairs_stage_wall = std::chrono::duration<double>(last_pair_end - first_pair_start).count();
  }
  return run;
}

}  // namespace

std::set<std::string> previous_report_files(const OutputDir& dir) {
  std::set<std::string> files;
  for (const std::string& f : dir.previous_files()) {
    if (f.rfind("report/", 0) == 0) files.insert(f);
  }
  return files;
}

void PairTotals::add(const PairOutcome& o) {
  if (!o.ok) return;
  if (o.match_seconds < 0) {
    ++resumed;
  } else {
    match_seconds += o.match_seconds;
  }
  ++matched;
}

std::set<std::string> results_db_names() {
  std::set<std::string> names = {"results.sqlite", "results.sqlite.vacuum"};
  for (const std::string& f : ResultsDb::staging_files("results.sqlite.staged")) names.insert(f);
  return names;
}

std::string results_db_staging_path(const std::string& out_dir) {
  return (fs::path(out_dir) / "results.sqlite.staged").string();
}

RunReport write_run_outputs(const RunConfig& config, OutputDir& dir,
                            const std::vector<ModelOutputs>& models, const PairTotals& totals,
                            const RunFigures& figures, ResultsDb& db, bool quiet,
                            const CollectedAnswers* collected) {
  Progress progress(quiet);
  RunReport report;
  const fs::path out_dir(dir.path());
  const fs::path summary_path = out_dir / "summary.json";
  report.summary_path = summary_path.string();
  const int model_count = static_cast<int>(models.size());
  // The pair stage's figures, from the database (whichever run, resume or shard added them).
  const ResultsDb::PairFigures pair_figures = db.pair_figures();
  const int pair_count = pair_figures.matched + static_cast<int>(pair_figures.failed_pairs.size());
  report.models = model_count;
  report.pairs = pair_count;
  report.pairs_matched = pair_figures.matched;
  report.pairs_resumed = totals.resumed;
  report.extractions = figures.extractions;
  report.cache_hits = figures.cache_hits;

  // Every file this writes is listed in the folder's marker first; `written` is what exists at
  // the end (the pair files are already there: their names join it in the scan of the pairs).
  std::set<std::string> written;
  {
    std::vector<std::string> ids;
    for (const ModelOutputs& m : models) ids.push_back(m.id);
    std::set<std::string> planned = model_export_names(ids);
    for (const char* name : {"collection.json", "summary.json", "summary.json.staged"}) planned.insert(name);
    const std::set<std::string> db_names = results_db_names();
    planned.insert(db_names.begin(), db_names.end());
    dir.record(planned);
  }
  auto put = [&](const std::string& name, const std::string& bytes) {
    write_file_atomic((out_dir / name).string(), bytes);
    written.insert(name);
  };

  // Per-model records and skeleton exports (deterministic; no timings).
  write_model_exports(out_dir, models, written);
  eval::Summary summary;
  std::vector<eval::ModelRecord> records;
  for (const ModelOutputs& m : models) {
    records.push_back(m.record);
    if (m.ok) continue;
    ++report.failed_models;
    summary.failed_models.push_back({m.id, m.failed_stage, m.error});
  }

  // The collection stage: every pair re-chosen from the answers in the database (deterministic),
  // its answers added to it. A problem there (say, an inconsistent pair) is reported and leaves
  // the pairwise results.
  eval::Method final_method = eval::Method::kElectorsVoting;
  double collection_seconds = -1.0;
  int collection_changed = 0;
  // Each pair's collection.json entry when the stage ran, for the report.
  std::map<std::string, eval::CollectionEntry> collection_entries;
  // Pair pages are made from the pair files, so only a run that writes them has pages.
  const bool pair_pages = config.report.enabled && config.report.pair_pages && totals.pair_files;
  if (config.collection.enabled && collected != nullptr) {
    final_method = eval::Method::kCollectionConsistency;
    collection_seconds = collected->seconds;
    collection_changed = collected->pairs_changed;
  } else if (config.collection.enabled) {
    try {
      // collection.json is a per-pair file like the pair files, and the report's pair pages show
      // the entries.
      CollectionStageOutputs outputs;
      outputs.text = totals.pair_files;
      outputs.entries = pair_pages;
      outputs.on_entry = [&](const eval::CollectionEntry& entry) { db.add_collection_entry(entry); };
      const AnswerSource answers = [&](const std::vector<std::string>* ids,
                                       const std::function<void(const AnsweredPair&)>& visit) {
        db.scan_answers(ids, visit);
      };
      CollectionStageResult collection = run_collection_stage(config, records, answers, answers, outputs);
      if (totals.pair_files) put("collection.json", std::move(collection.text));
      collection_entries = std::move(collection.entries);
      final_method = eval::Method::kCollectionConsistency;
      collection_seconds = collection.seconds;
      collection_changed = collection.pairs_changed;
    } catch (const DiskFullError&) {
      throw;
    } catch (const std::exception& e) {
      progress.error(std::string("collection stage: ") + e.what() +
                     " (summary figures are electors voting's)");
    }
  }

  // Landmark coverage per model, from the records (a merge reads them back from models.json).
  std::vector<eval::ModelCoverage> coverage;
  for (const ModelOutputs& m : models) {
    if (!m.ok) continue;
    coverage.push_back({m.id, m.record.model_class, m.record.landmarks, m.record.labelled_features});
  }
  const eval::PooledCoverage pooled_coverage = eval::pool_coverage(coverage);

  // The figures of the tables, folded from the database's scored pairs in pair order; the
  // report's list of pairs from the same pass.
  const std::vector<double> thresholds = {0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
  eval::TableFigures table_figures(thresholds);
  std::vector<eval::ReportPair> report_pairs;
  // pairs.csv, one row per pair and method (about 0.3 kB a pair), is a per-pair file like the
  // pair files and follows their limit; results.sqlite's pair_count_details holds the same rows.
  std::vector<eval::ScoredPair> csv_pairs;
  db.scan_pairs([&](ResultsDb::ScannedPair& p) {
    if (totals.pair_files) written.insert("pairs/" + pair_file_name(p.pair.a, p.pair.b));
    if (p.scored) table_figures.add(p.pair);
    if (config.report.enabled) {
      eval::ReportPair pair;
      pair.file = "pairs/" + pair_file_name(p.pair.a, p.pair.b);
      pair.a = p.pair.a;
      pair.b = p.pair.b;
      pair.scored = p.scored;
      pair.truncated = p.truncated;
      pair.electors = p.electors;
      if (p.scored) pair.counts = p.pair.by_method;
      report_pairs.push_back(std::move(pair));
    }
    if (p.scored && totals.pair_files) csv_pairs.push_back(std::move(p.pair));
  });

  std::vector<std::string> ids;
  for (const ModelOutputs& m : models) ids.push_back(m.id);
  std::vector<eval::Method> method_list = {eval::Method::kElectorsVoting};
  if (final_method == eval::Method::kCollectionConsistency) method_list.insert(method_list.begin(), final_method);
  if (config.matching.run_best_elector) method_list.push_back(eval::Method::kBestElector);
  if (config.matching.run_assignment) method_list.push_back(eval::Method::kAssignment);
  std::vector<std::string> methods;
  for (const eval::Method m : method_list) methods.push_back(eval::name(m));
  std::vector<LevelStatistics> levels;
  for (const auto& [level, stats] : pair_figures.levels) levels.push_back(stats);
  // Each table is rendered when it is written: the per-pair ones grow with the pairs, so they are
  // not all held at once.
  using Render = std::function<std::string()>;
  std::vector<std::pair<std::string, Render>> table_files = {
      {"methods.md", [&] { return eval::method_table_markdown(table_figures, methods); }},
      {"methods.csv", [&] { return eval::method_table_csv(table_figures, methods); }},
      {"classes.md", [&] { return eval::class_table_markdown(table_figures, methods); }},
      {"classes.csv", [&] { return eval::class_table_csv(table_figures, methods); }},
      {"levels.md", [&] { return eval::level_table_markdown(levels); }},
      {"levels.csv", [&] { return eval::level_table_csv(levels); }},
      {"coverage.md", [&] { return eval::coverage_table_markdown(coverage); }},
      {"confidence.md", [&] { return eval::confidence_table_markdown(table_figures, methods); }},
      {"confidence.csv", [&] { return eval::confidence_table_csv(table_figures, methods); }},
      {"search_steps.md", [&] { return eval::search_step_table_markdown(pair_figures.search_steps); }},
      {"search_steps.csv", [&] { return eval::search_step_table_csv(pair_figures.search_steps); }},
      {"coverage.csv", [&] { return eval::coverage_table_csv(coverage); }}};
  if (totals.pair_files) {
    table_files.emplace_back("pairs.csv", [&] { return eval::pair_matrix_csv(csv_pairs, ids, methods); });
  }
  for (const eval::Method method : method_list) {
    table_files.emplace_back(std::string("pairs_") + eval::name(method) + ".md", [&, method] {
      eval::PairMatrix matrix(ids);
      db.scan_counts(method, [&](const std::string& a, const std::string& b, const eval::MatchCounts& c) {
        matrix.add(a, b, c);
      });
      return matrix.markdown();
    });
  }
  {
    std::set<std::string> planned;
    for (const auto& [name, render] : table_files) planned.insert("tables/" + name);
    dir.record(planned);
  }
  for (const auto& [name, render] : table_files) put("tables/" + name, render());
  std::vector<eval::ScoredPair>().swap(csv_pairs);

  // summary.json last: its presence means the run completed.
  for (const std::string& method : methods) {
    const eval::PooledCounts pooled = table_figures.pooled(method);
    eval::MethodSummary& entry = summary.methods[method];
    entry.pooled = {pooled.counts, pooled.pairs};
    entry.empty_pairs = static_cast<long>(table_figures.empty_pairs(method).size());
    for (const eval::ConfidencePoint& point : table_figures.confidence_curve(method)) {
      entry.confidence_curve.push_back({point.threshold, point.kept, point.precision(), point.recall()});
    }
  }
  for (const auto& [key, counts] : table_figures.classes()) {
    for (const auto& [method, pooled] : counts.methods) {
      summary.classes[key][method] = {pooled.counts, counts.pairs};
    }
  }
  const eval::PooledCounts main_counts = table_figures.pooled(eval::name(final_method));
  summary.counts = main_counts.counts;
  summary.method = final_method;
  summary.name = config.name;
  summary.scored_pairs = main_counts.pairs;
  summary.pairs = pair_count;
  summary.pairs_matched = pair_figures.matched;
  summary.pairs_resumed = totals.resumed;
  summary.failed_pairs = pair_figures.failed_pairs;
  summary.models = model_count;
  // Pairs of the final answer that came back empty although both models share >= 4 landmarks.
  summary.empty_pairs = table_figures.empty_pairs(eval::name(final_method));
  summary.search_steps = pair_figures.search_steps;
  summary.coverage = pooled_coverage;
  summary.extractions = figures.extractions;
  summary.cache_hits = figures.cache_hits;
  summary.electors = pair_figures.electors;
  summary.truncated_pairs = pair_figures.truncated;
  summary.threads = figures.threads;
  summary.timings_seconds = figures.timings_seconds;
  const double pairs_wall = figures.timings_seconds.value("pairs_stage_wall", 0.0);
  summary.timings_seconds["pairs_per_second"] =
      pairs_wall > 0 ? json((pair_figures.matched - totals.resumed) / pairs_wall) : json(nullptr);
  if (collection_seconds >= 0.0) {
    summary.timings_seconds["collection_stage"] = collection_seconds;
    summary.collection_pairs_changed = collection_changed;
  }
  summary.options = {{"skeleton", options_to_json(config.skeleton)},
                     {"matching", options_to_json(config.matching)},
                     {"collection", options_to_json(config.collection)},
                     {"eval", options_to_json(config.eval)},
                     {"report", options_to_json(config.report)},
                     {"outputs", options_to_json(config.outputs)}};
  // results.sqlite: the pairs are in already; the models and the pooled figures complete it.
  {
    db.add_models(records);
    db.add_summary(summary);
    db.finish((out_dir / "results.sqlite").string());
    written.insert("results.sqlite");
  }

  // Staged: the report reads it, and summary.json appears (atomically) only after the report,
  // so a run killed while writing the report does not look complete.
  const fs::path staged_summary = out_dir / "summary.json.staged";
  put("summary.json.staged", eval::summary_file_text(summary));

  // The HTML report, rendered from what this function holds; a report problem does not fail the
  // run, a full disk does. It is written into an evbatch-owned staging folder and moved into
  // report/ when complete.
  std::map<std::string, std::string> mesh_paths;
  for (const ModelSpec& m : config.models) mesh_paths[m.id] = m.mesh;
  eval::ReportOptions report_options;
  report_options.write_pair_pages = pair_pages;
  try {
    if (config.report.enabled) {
      if (config.report.pair_pages && !totals.pair_files) {
        progress.log("report: no pair pages: this run writes no pair files (" +
                     std::to_string(models.size()) + " models > outputs.pair_files_max_models " +
                     std::to_string(config.outputs.pair_files_max_models) + ")");
      }
      eval::RunView view;
      view.summary = summary;
      for (const ModelOutputs& m : models) {
        view.models.push_back(m.record);
        // Skeletons and display proxies are drawn on pair pages only (and are large: ~1 MB a
        // parsed skeleton), so without pair pages they are not loaded.
        if (!m.ok || !report_options.write_pair_pages) continue;
        const ModelExports exports = m.exports();
        view.skeletons[m.id] = json::parse(exports.skeleton_json);
        if (!exports.display_json.empty()) {
          view.displays[m.id] = eval::display_from_json(json::parse(exports.display_json),
                                                        "skeletons/" + m.id + ".display.json");
        }
      }
      view.collection_pairs = std::move(collection_entries);
      view.pairs = std::move(report_pairs);
      if (totals.pair_files) {
        view.load_pair = [&](const std::string& name) { return read_pair_file((out_dir / name).string()); };
      }
      const eval::ReportResult html = eval::render_report(
          view,
          [&](const std::string& id) -> std::optional<eval::ReportMesh> {
            mesh::TriangleMesh mesh = mesh::read_mesh(mesh_paths.at(id));
            return eval::ReportMesh{std::move(mesh.vertices), std::move(mesh.triangles)};
          },
          report_options);
      for (const std::string& problem : html.problems) progress.warning("report: " + problem);
      const fs::path staging = out_dir / kReportStagingName;
      std::error_code error;
      fs::remove_all(staging, error);
      for (const auto& [name, bytes] : html.files) write_file_atomic((staging / name).string(), bytes);
      publish_report(dir, staging, html, written);
      char seconds[32];
      std::snprintf(seconds, sizeof seconds, "%.2f", html.seconds);
      progress.log("report: " + (out_dir / "report" / "index.html").string() + " (" +
                   std::to_string(html.files.size()) + " files, " + std::to_string(html.bytes) +
                   " bytes, " + seconds + " s to render)");
    }
  } catch (const DiskFullError&) {
    throw;
  } catch (const std::exception& e) {
    progress.error(std::string("report: ") + e.what());
  }
  // The previous run's report files that the new report did not replace (all of them when this
  // run wrote none), now that the new one is in place.
  dir.remove_previous(written);
  std::set<std::string> final_files = written;
  final_files.erase("summary.json.staged");
  final_files.insert("summary.json");
  dir.finish(final_files);
  fs::rename(staged_summary, summary_path);

  auto show = [](std::optional<double> v) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%.3f", v.value_or(0.0));
    return v ? std::string(buffer) : std::string("-");
  };
  progress.log("done: " + std::to_string(pair_figures.matched) + "/" + std::to_string(pair_count) +
               " pairs, precision " + show(main_counts.counts.precision()) + ", recall " +
               show(main_counts.counts.recall()) + "; " + std::to_string(report.failed_models) +
               " failed models; " + summary_path.string());
  report.exit_code = (model_count > 0 && report.failed_models == model_count) ? 3 : 0;
  return report;
}

RunReport run_batch(const RunConfig& config, const RunOptions& options) {
  const auto run_start = std::chrono::steady_clock::now();
  const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, threads);
  Progress progress(options.quiet);
  const bool sharded = options.shard_count > 0;
  if (sharded && (options.shard < 1 || options.shard > options.shard_count)) {
    throw std::invalid_argument("shard " + std::to_string(options.shard) + " of " +
                                std::to_string(options.shard_count) + " does not exist");
  }

  const std::vector<std::pair<int, int>> all_pairs = select_pairs(config);
  std::vector<int> model_indices, pair_indices;
  if (sharded) {
    const ShardPlan plan = plan_shards(config, all_pairs, {options.shard_count});
    model_indices = plan.shards[options.shard - 1].models;
    pair_indices = plan.shards[options.shard - 1].pairs;
  } else {
    model_indices = models_to_prepare(config, all_pairs);
    for (int k = 0; k < static_cast<int>(all_pairs.size()); ++k) pair_indices.push_back(k);
  }
  // Everything that can be checked is checked before the previous outputs are touched: the
  // folder is ours and not in use (OutputDir), the cache is usable.
  CacheAccess cache;
  try {
    cache = open_cache(config.cache_dir, config.skeleton.extraction_timeout_seconds);
  } catch (const DiskFullError&) {
    throw;
  } catch (const std::exception& e) {
    throw OutputDirError(e.what());
  }
  if (!cache.warning.empty()) progress.warning(cache.warning);
  const std::string dir_path = sharded ? shard_dir(config.output_dir, options.shard, options.shard_count)
                                       : config.output_dir;
  if (sharded) OutputDir::mark_parent(config.output_dir, {"shards"});
  OutputDir dir = OutputDir::claim(dir_path, {"shards"});
  const fs::path out_dir(dir_path);
  // Listed before anything is written, so a killed run leaves nothing unlisted; a resumed run
  // keeps its pair files (each is checked again before it is reused), or, without pair files,
  // its database.
  const bool pair_files = writes_pair_files(config);
  std::set<std::string> pair_names;
  for (int k : pair_files ? pair_indices : std::vector<int>{}) {
    pair_names.insert("pairs/" + pair_file_name(config.models[all_pairs[k].first].id,
                                                config.models[all_pairs[k].second].id));
  }
  {
    std::vector<std::string> ids;
    for (int m : model_indices) ids.push_back(config.models[m].id);
    std::set<std::string> planned = model_export_names(ids);
    planned.insert(pair_names.begin(), pair_names.end());
    planned.insert(sharded ? "shard.json" : "summary.json");
    const std::set<std::string> db_names = results_db_names();
    planned.insert(db_names.begin(), db_names.end());
    dir.record(planned);
  }
  // The results database; a resumed run without pair files continues the interrupted run's (or
  // a copy of the finished run's), which its pairs are then taken from.
  const std::string db_staging = results_db_staging_path(dir_path);
  std::optional<ResultsDb> db;
  std::set<std::string> keep = previous_report_files(dir);
  if (options.resume && !pair_files) {
    try {
      db = ResultsDb::reopen(db_staging, (out_dir / "results.sqlite").string());
      for (const std::string& f : ResultsDb::staging_files(db_staging)) {
        keep.insert(fs::path(f).filename().string());
      }
    } catch (const DiskFullError&) {
      throw;
    } catch (const std::runtime_error& e) {
      progress.warning(std::string(e.what()) + ": every pair is matched again");
    }
  }
  if (options.resume) keep.insert(pair_names.begin(), pair_names.end());
  dir.remove_previous(keep);
  if (!db) db = ResultsDb::create(db_staging);
  progress.log("evbatch: " + config.name +
               (sharded ? " shard " + std::to_string(options.shard) + "/" +
                              std::to_string(options.shard_count)
                        : std::string()) +
               ": " + std::to_string(model_indices.size()) + " models, " +
               std::to_string(pair_indices.size()) + " pairs, " + std::to_string(threads) +
               " threads");

  if (db->stored_pairs().size() > 0) {
    progress.log("resume: " + std::to_string(db->stored_pairs().size()) + " pairs in " + db_staging);
  }
  PairExecution run = execute_pairs(config, options, cache, model_indices, all_pairs, pair_indices,
                                    out_dir, pair_files, *db, progress);
  // A resumed run's stored pairs that are no longer the run's go before its outputs read it.
  db->drop_undecided();
  run.totals.pair_files = pair_files;

  std::vector<ModelOutputs> outputs;
  RunFigures figures;
  figures.threads = threads;
  double extraction_seconds = 0.0, feature_seconds = 0.0;
  json model_figures = json::array();
  json extraction_per_model = json::object();  // models extracted in this run (not cache hits)
  for (int m : model_indices) {
    const PreparedModel& model = run.models[m];
    outputs.push_back(model_outputs(model));
    figures.extractions += model.extracted ? 1 : 0;
    figures.cache_hits += model.cache_hit ? 1 : 0;
    extraction_seconds += model.extraction_seconds;
    if (model.extracted) extraction_per_model[model.spec.id] = model.extraction_seconds;
    feature_seconds += model.feature_seconds;
    model_figures.push_back({{"id", model.spec.id},
                             {"extracted", model.extracted},
                             {"cache_hit", model.cache_hit},
                             {"extraction_seconds", model.extraction_seconds},
                             {"feature_seconds", model.feature_seconds}});
  }
  figures.timings_seconds = {{"total", seconds_since(run_start)},
                             {"extraction", extraction_seconds},
                             {"extraction_per_model", extraction_per_model},
                             {"features", feature_seconds},
                             {"matching", run.totals.match_seconds},
                             {"pairs_stage_wall", run.pairs_stage_wall}};
  if (!sharded) {
    return write_run_outputs(config, dir, outputs, run.totals, figures, *db, options.quiet);
  }

  // A shard: its model exports, pair files and database (which the merge reads), then shard.json
  // (last: it marks the shard done).
  std::set<std::string> written;
  if (pair_files) {
    db->scan_pairs([&](ResultsDb::ScannedPair& p) { written.insert("pairs/" + pair_file_name(p.pair.a, p.pair.b)); });
  }
  write_model_exports(out_dir, outputs, written);
  {
    std::vector<eval::ModelRecord> records;
    for (const ModelOutputs& m : outputs) records.push_back(m.record);
    db->add_models(records);
    db->finish((out_dir / "results.sqlite").string());
    written.insert("results.sqlite");
  }
  RunReport report;
  report.models = static_cast<int>(model_indices.size());
  report.pairs = static_cast<int>(pair_indices.size());
  report.pairs_matched = run.totals.matched;
  report.pairs_resumed = run.totals.resumed;
  report.extractions = figures.extractions;
  report.cache_hits = figures.cache_hits;
  for (const ModelOutputs& m : outputs) report.failed_models += m.ok ? 0 : 1;
  figures.timings_seconds["total"] = seconds_since(run_start);
  const json manifest = {{"format", "evbatch.shard"},
                         {"version", kShardManifestVersion},
                         {"name", config.name},
                         {"shard", options.shard},
                         {"shards", options.shard_count},
                         {"config_fingerprint", config_fingerprint(config, options.shard_count)},
                         {"models", model_figures},
                         {"pairs", report.pairs},
                         {"threads", threads},
                         {"timings_seconds", figures.timings_seconds}};
  report.summary_path = (out_dir / "shard.json").string();
  written.insert("shard.json");
  dir.finish(written);
  write_file_atomic(report.summary_path, manifest.dump(1) + "\n");
  progress.log("done: shard " + std::to_string(options.shard) + "/" +
               std::to_string(options.shard_count) + ": " + std::to_string(run.totals.matched) +
               "/" + std::to_string(report.pairs) + " pairs; " + report.summary_path);
  report.exit_code = (report.models > 0 && report.failed_models == report.models) ? 3 : 0;
  return report;
}

}  // namespace evbatch::pipeline
