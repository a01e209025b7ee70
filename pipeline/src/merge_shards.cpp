// `evbatch merge`: the N shard results of `--shard K/N` combined into the outputs of one run, and
// `evbatch collect`: the collection stage for one shard's pairs, before the merge.

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <regex>
#include <set>
#include <stdexcept>

#include "evbatch/pipeline/batch_run.h"
#include "evbatch/pipeline/collection_stage.h"
#include "evbatch/pipeline/options_json.h"
#include "evbatch/pipeline/file_util.h"
#include "evbatch/pipeline/output_dir.h"
#include "evbatch/pipeline/run_files.h"
#include "evbatch/pipeline/shard_plan.h"

namespace evbatch::pipeline {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string shard_name(int k, int n) { return "shard " + std::to_string(k) + "/" + std::to_string(n); }

// The one N of the K-of-N folders under `root`, or an error saying what was found.
int discover_shard_count(const fs::path& root) {
  std::set<int> counts;
  const std::regex pattern("([0-9]+)-of-([0-9]+)");
  std::error_code error;
  for (fs::directory_iterator it(root, error), end; !error && it != end; it.increment(error)) {
    std::smatch match;
    const std::string name = it->path().filename().string();
    if (it->is_directory() && std::regex_match(name, match, pattern)) counts.insert(std::stoi(match[2]));
  }
  if (counts.empty()) {
    throw std::runtime_error("no shard results under " + root.string() +
                             " (run evbatch --config CONFIG --shard K/N for K = 1..N first)");
  }
  if (counts.size() > 1) {
    std::string found;
    for (int n : counts) found += (found.empty() ? "" : ", ") + std::to_string(n);
    throw std::runtime_error(root.string() + " holds shards of several runs (N = " + found +
                             "): pass --shards N");
  }
  return *counts.begin();
}

// A shard's JSON file; the error names the shard and the file.
json read_shard_json(const fs::path& path, const std::string& who) {
  try {
    return read_json_file(path.string());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(who + ": " + e.what());
  }
}

// Every shard's shard.json, checked: present (the shard finished), the manifest of that shard of
// N, made from `config` (its fingerprint) and with its results.sqlite. Throws naming every missing
// shard, or the first foreign one.
std::vector<json> read_manifests(const RunConfig& config, int n, const std::string& fingerprint) {
  std::vector<json> manifests(n);
  std::vector<std::string> missing;
  for (int k = 1; k <= n; ++k) {
    const fs::path manifest = fs::path(shard_dir(config.output_dir, k, n)) / "shard.json";
    if (!fs::is_regular_file(manifest)) {
      missing.push_back(shard_name(k, n) + " (" + manifest.string() +
                        (fs::is_directory(manifest.parent_path()) ? " absent: the shard did not finish)"
                                                                  : " absent: the shard never ran)"));
      continue;
    }
    json& m = manifests[k - 1] = read_shard_json(manifest, shard_name(k, n));
    if (m.value("format", "") != "evbatch.shard" || m.value("version", 0) != kShardManifestVersion ||
        m.value("shard", 0) != k || m.value("shards", 0) != n) {
      throw std::runtime_error(shard_name(k, n) + ": " + manifest.string() +
                               " is not the manifest of " + shard_name(k, n));
    }
    if (m.value("config_fingerprint", "") != fingerprint) {
      throw std::runtime_error(shard_name(k, n) + ": " + manifest.string() +
                               " was made from another config or other options than " +
                               config.source + " (rerun the shard)");
    }
    if (!fs::is_regular_file(manifest.parent_path() / "results.sqlite")) {
      throw std::runtime_error(shard_name(k, n) + ": " + (manifest.parent_path() / "results.sqlite").string() +
                               " absent (the shard's results)");
    }
  }
  if (!missing.empty()) {
    std::string text = std::to_string(missing.size()) + " of " + std::to_string(n) +
                       " shards missing or incomplete:";
    for (const std::string& m : missing) text += "\n  " + m;
    throw std::runtime_error(text);
  }

  return manifests;
}

// Each model's record from the first shard that prepared it (its models.json), with that shard,
// by config index; a model no shard prepared has shard 0.
std::vector<std::pair<int, eval::ModelRecord>> shard_records(const RunConfig& config, int n, bool quiet) {
  std::vector<std::pair<int, eval::ModelRecord>> out(config.models.size());
  std::map<std::string, int> index_of;
  for (int i = 0; i < static_cast<int>(config.models.size()); ++i) index_of[config.models[i].id] = i;
  for (int k = 1; k <= n; ++k) {
    const fs::path records_path = fs::path(shard_dir(config.output_dir, k, n)) / "models.json";
    std::vector<eval::ModelRecord> records;
    try {
      records = read_models_file(records_path.string());
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(shard_name(k, n) + ": " + e.what());
    }
    for (eval::ModelRecord& record : records) {
      const auto at = index_of.find(record.id);
      if (at == index_of.end()) {
        throw std::runtime_error(shard_name(k, n) + ": " + records_path.string() + ": model '" +
                                 record.id + "' is not in " + config.source);
      }
      auto& [shard, kept] = out[at->second];
      if (shard != 0) {
        if (eval::to_json(record) != eval::to_json(kept) && !quiet) {
          std::fprintf(stderr, "warning: %s: model %s differs from an earlier shard's; using the earlier\n",
                       shard_name(k, n).c_str(), record.id.c_str());
        }
        continue;
      }
      shard = k;
      kept = std::move(record);
    }
  }
  return out;
}

}  // namespace

RunReport run_merge(const RunConfig& config, const MergeOptions& options) {
  const auto merge_start = std::chrono::steady_clock::now();
  const fs::path out_dir(config.output_dir);
  const fs::path shards_root = out_dir / "shards";
  // The folder must be ours and not in use before anything is read or written.
  OutputDir dir = OutputDir::claim(config.output_dir, {"shards"});
  const int n = options.shard_count > 0 ? options.shard_count : discover_shard_count(shards_root);
  const std::string fingerprint = config_fingerprint(config, n);
  const std::vector<std::pair<int, int>> all_pairs = select_pairs(config);
  const ShardPlan plan = plan_shards(config, all_pairs, {n});

  // Check every shard before touching the outputs: a missing or foreign shard changes nothing.
  const std::vector<json> manifests = read_manifests(config, n, fingerprint);

  if (!options.quiet) {
    std::fprintf(stderr, "evbatch merge: %s: %d shards, %zu models, %zu pairs\n", config.name.c_str(), n,
                 config.models.size(), all_pairs.size());
  }

  // The shards' databases, copied into the run's: every pair once, those of the shard plan. The
  // folder is ours (claimed above) and the staging database is one of its files.
  dir.record(results_db_names());
  ResultsDb db = ResultsDb::create(results_db_staging_path(config.output_dir));
  const bool pair_files = writes_pair_files(config);
  // The collection stage's answers that `evbatch collect` added to every shard are used when they
  // were made with this config's collection options from these shards' pairs (checked below) and
  // the run writes no pair files (collection.json and the pair pages come from the stage itself).
  bool collected = config.collection.enabled && !pair_files;
  std::vector<std::string> collected_from;
  CollectedAnswers collected_answers;
  for (const json& m : manifests) {
    const json* c = m.contains("collection") ? &m.at("collection") : nullptr;
    if (c == nullptr || c->value("options", json()) != options_to_json(config.collection)) {
      collected = false;
      continue;
    }
    collected_from.push_back(c->value("inputs", ""));
    collected_answers.pairs_changed += c->value("pairs_changed", 0);
    collected_answers.seconds += c->value("seconds", 0.0);
  }
  std::vector<ResultsDb::StoredPair> pairs(all_pairs.size());
  std::vector<int> shard_of(all_pairs.size(), 0);
  RunFigures figures;
  double extraction = 0, features = 0, matching = 0, pairs_wall_max = 0, shard_total_max = 0;
  for (int k = 1; k <= n; ++k) {
    const fs::path dir = shard_dir(config.output_dir, k, n);
    std::vector<ResultsDb::StoredPair> held;
    try {
      held = db.add_database((dir / "results.sqlite").string(), collected);
    } catch (const DiskFullError&) {
      throw;
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(shard_name(k, n) + ": " + e.what());
    }
    std::vector<int> indices;
    for (const ResultsDb::StoredPair& p : held) indices.push_back(p.id);
    if (indices != plan.shards[k - 1].pairs) {
      throw std::runtime_error(shard_name(k, n) + ": " + (dir / "results.sqlite").string() +
                               " holds other pairs than the shard plan (mesh files changed "
                               "since the shard ran?)");
    }
    for (ResultsDb::StoredPair& p : held) {
      const auto [first, second] = all_pairs[p.id];
      if (p.a != config.models[first].id || p.b != config.models[second].id) {
        throw std::runtime_error(shard_name(k, n) + ": " + (dir / "results.sqlite").string() +
                                 ": pair " + std::to_string(p.id) + " is " + p.a + "__" + p.b +
                                 ", not the config's " + config.models[first].id + "__" +
                                 config.models[second].id);
      }
      // With pair files, the shard's file of each matched pair is copied below: it must be there
      // and be the pair its database holds.
      if (p.ok && pair_files) {
        const fs::path file = dir / "pairs" / pair_file_name(p.a, p.b);
        if (!read_pair_file_if_current(file.string(), p.fingerprint)) {
          throw std::runtime_error(shard_name(k, n) + ": " + file.string() +
                                   " is missing, unreadable or not the pair its results.sqlite holds");
        }
      }
      shard_of[p.id] = k;
      pairs[p.id] = std::move(p);
    }
    const json& m = manifests[k - 1];
    for (const json& model : m.at("models")) {
      figures.extractions += model.at("extracted").get<bool>() ? 1 : 0;
      figures.cache_hits += model.at("cache_hit").get<bool>() ? 1 : 0;
    }
    const json& t = m.at("timings_seconds");
    extraction += t.value("extraction", 0.0);
    features += t.value("features", 0.0);
    matching += t.value("matching", 0.0);
    pairs_wall_max = std::max(pairs_wall_max, t.value("pairs_stage_wall", 0.0));
    shard_total_max = std::max(shard_total_max, t.value("total", 0.0));
    figures.threads = std::max(figures.threads, m.value("threads", 0));
  }

  // Each shard's answers were made from the pairs of all shards: every one must name these.
  if (collected) {
    const std::string digest = db.pairs_digest();
    for (const std::string& inputs : collected_from) collected = collected && inputs == digest;
    if (!collected) {
      db.drop_collection_answers();
      if (!options.quiet) {
        std::fprintf(stderr, "evbatch merge: the shards' collection answers were made from other "
                             "shard results; running the collection stage here\n");
      }
    }
  }

  // Model outputs: each model from the first shard that prepared it.
  std::vector<std::pair<int, eval::ModelRecord>> records = shard_records(config, n, options.quiet);
  std::vector<ModelOutputs> models(config.models.size());
  std::vector<char> found(config.models.size(), 0);
  for (std::size_t i = 0; i < records.size(); ++i) {
    auto& [k, record] = records[i];
    if (k == 0) continue;
    const fs::path dir = shard_dir(config.output_dir, k, n);
    const std::string id = record.id;
    ModelOutputs& out = models[i];
    out.id = id;
    out.ok = record.ok;
    if (out.ok) {
      const std::string base = (dir / "skeletons" / id).string();
      // The exports are read when they are written; a missing one stops the merge here, before
      // any output is touched.
      for (const auto& [suffix, field] : kModelExportFiles) {
        std::error_code error;
        if (!fs::is_regular_file(base + suffix, error)) {
          throw std::runtime_error(shard_name(k, n) + ": " + base + suffix +
                                   ": missing (the shard lists model '" + id + "' as prepared)");
        }
      }
      out.exports = [base] {
        ModelExports exports;
        for (const auto& [suffix, field] : kModelExportFiles) exports.*field = read_file(base + suffix);
        return exports;
      };
    } else {
      out.failed_stage = record.stage;
      out.error = record.reason;
    }
    out.record = std::move(record);
    found[i] = 1;
  }
  std::vector<ModelOutputs> prepared;  // the models a single run prepares, in config order
  for (const int i : models_to_prepare(config, all_pairs)) {
    if (!found[i]) {
      throw std::runtime_error("no shard holds model '" + config.models[i].id + "' (shard folders " +
                               shards_root.string() + " edited?)");
    }
    prepared.push_back(std::move(models[i]));
  }

  // The outputs: pair files as the shards wrote them (when the run keeps pair files), then what
  // a single run writes.
  std::set<std::string> pair_names = results_db_names();
  pair_names.insert("summary.json");
  for (const ResultsDb::StoredPair& p : pairs) {
    if (p.ok && pair_files) pair_names.insert("pairs/" + pair_file_name(p.a, p.b));
  }
  dir.record(pair_names);
  std::set<std::string> keep = previous_report_files(dir);
  for (const std::string& f : ResultsDb::staging_files(results_db_staging_path(config.output_dir))) {
    keep.insert(fs::path(f).filename().string());
  }
  dir.remove_previous(keep);
  // The shards' pair files, one at a time, when the run keeps them; everything else is made from
  // the merged database.
  PairTotals totals;
  totals.pair_files = pair_files;
  for (int index = 0; index < static_cast<int>(pairs.size()); ++index) {
    ResultsDb::StoredPair& p = pairs[index];
    if (p.ok && pair_files) {
      const fs::path source = fs::path(shard_dir(config.output_dir, shard_of[index], n)) / "pairs" / pair_file_name(p.a, p.b);
      write_file_atomic((out_dir / "pairs" / pair_file_name(p.a, p.b)).string(), read_file(source.string()));
    }
    totals.matched += p.ok ? 1 : 0;
    p = ResultsDb::StoredPair{};
  }
  figures.timings_seconds = {{"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - merge_start).count()},
                             {"extraction", extraction},
                             {"features", features},
                             {"matching", matching},
                             {"pairs_stage_wall", pairs_wall_max},
                             {"shard_total_max", shard_total_max}};
  return write_run_outputs(config, dir, prepared, totals, figures, db, options.quiet,
                           collected ? &collected_answers : nullptr);
}

RunReport run_collect(const RunConfig& config, const CollectOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  const int n = options.shard_count, k = options.shard;
  if (n < 1 || k < 1 || k > n) {
    throw std::invalid_argument("shard " + std::to_string(k) + " of " + std::to_string(n) + " does not exist");
  }
  if (!config.collection.enabled) {
    throw std::runtime_error("collect: the collection stage is off in " + config.source +
                             " (collection.enabled)");
  }
  const std::string fingerprint = config_fingerprint(config, n);
  const std::vector<std::pair<int, int>> all_pairs = select_pairs(config);
  // Every shard must be done: the third models' answers come from all of them.
  const std::vector<json> manifests = read_manifests(config, n, fingerprint);
  const fs::path own = shard_dir(config.output_dir, k, n);
  OutputDir dir = OutputDir::claim(own.string());
  if (!options.quiet) {
    std::fprintf(stderr, "evbatch collect: %s: shard %d/%d, %zu pairs\n", config.name.c_str(), k, n,
                 plan_shards(config, all_pairs, {n}).shards[k - 1].pairs.size());
  }

  // The models as a single run lists them (the third models are drawn from those).
  std::vector<std::pair<int, eval::ModelRecord>> by_index = shard_records(config, n, options.quiet);
  std::vector<eval::ModelRecord> records;
  for (const int i : models_to_prepare(config, all_pairs)) {
    if (by_index[i].first == 0) {
      throw std::runtime_error("no shard holds model '" + config.models[i].id + "'");
    }
    records.push_back(by_index[i].second);
  }
  std::vector<eval::ModelRecord> own_records;
  try {
    own_records = read_models_file((own / "models.json").string());
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(shard_name(k, n) + ": " + e.what());
  }

  // The third models' answers from every shard's database, read one shard at a time; the
  // digests of all shards' pairs name what the answers were made from.
  std::vector<std::string> digests;
  const AnswerSource thirds = [&](const std::vector<std::string>* ids,
                                  const std::function<void(const AnsweredPair&)>& visit) {
    digests.clear();
    for (int j = 1; j <= n; ++j) {
      const std::string path = (fs::path(shard_dir(config.output_dir, j, n)) / "results.sqlite").string();
      try {
        ResultsDb shard = ResultsDb::open_read_only(path);
        digests.push_back(shard.pairs_digest());
        shard.scan_answers(ids, visit);
      } catch (const DiskFullError&) {
        throw;
      } catch (const std::runtime_error& e) {
        throw std::runtime_error(shard_name(j, n) + ": " + e.what());
      }
    }
  };
  // The shard's own database again, with its pairs' answers added; replaced when complete.
  dir.record(results_db_names());
  const std::string staging = results_db_staging_path(own.string());
  ResultsDb db = ResultsDb::create(staging);
  try {
    (void)db.add_database((own / "results.sqlite").string());
  } catch (const DiskFullError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(shard_name(k, n) + ": " + e.what());
  }
  db.add_models(own_records);
  CollectionStageOutputs outputs;
  outputs.text = false;
  outputs.entries = false;
  outputs.on_entry = [&](const eval::CollectionEntry& entry) { db.add_collection_entry(entry); };
  const AnswerSource pairs = [&](const std::vector<std::string>* ids,
                                 const std::function<void(const AnsweredPair&)>& visit) {
    db.scan_answers(ids, visit);
  };
  const CollectionStageResult result = run_collection_stage(config, records, thirds, pairs, outputs);
  db.finish((own / "results.sqlite").string());

  // shard.json records the answers last: the merge reads it before the database.
  json manifest = manifests[k - 1];
  manifest["collection"] = {{"options", options_to_json(config.collection)},
                            {"inputs", ResultsDb::digest_sum(digests)},
                            {"pairs", result.pairs},
                            {"pairs_changed", result.pairs_changed},
                            {"seconds", result.seconds}};
  const std::string manifest_path = (own / "shard.json").string();
  write_file_atomic(manifest_path, manifest.dump(1) + "\n");
  dir.finish(dir.previous_files());
  RunReport report;
  report.pairs = result.pairs;
  report.summary_path = manifest_path;
  if (!options.quiet) {
    std::fprintf(stderr, "done: collect shard %d/%d: %d pairs (%d changed) in %.1f s; %s\n", k, n,
                 result.pairs, result.pairs_changed,
                 std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                 manifest_path.c_str());
  }
  return report;
}

}  // namespace evbatch::pipeline
