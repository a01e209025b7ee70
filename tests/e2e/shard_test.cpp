// Sharded runs: `evbatch --shard K/N` for K = 1..N followed by `evbatch merge` writes
// the bytes of a single run; a missing or incomplete shard is an error naming it; shards that
// share one skeleton cache (running at the same time) leave it intact. Skips without the zoo.

#include <gtest/gtest.h>

#include <set>

#include "e2e_support.h"

namespace evbatch::e2e {
namespace {

using nlohmann::json;

// Three zoo quadrupeds, a model in a class of its own (in no pair: some shard must still prepare
// it) and a broken mesh (a failed model and failed pairs go through the shards, too).
fs::path write_config(const TempDir& dir, const fs::path& meshes) {
  const fs::path torn = dir / "inputs" / "torn.off";
  write_bytes(torn, "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2");
  json models = json::array();
  for (const std::string id : {"cow", "elephant", "triceratops"}) {
    models.push_back(model_entry(id, meshes / (id + ".off"), zoo_landmarks(id), "quadruped"));
  }
  models.push_back(model_entry("torn", torn, std::nullopt, "quadruped"));
  models.push_back(model_entry("lonely_cow", meshes / "cow.off", zoo_landmarks("cow"), "loner"));
  const fs::path path = write_run_config(dir.path(), models, "shard-e2e");
  json config = read_json(path);
  config["pairs"] = "within_class";
  write_bytes(path, config.dump(2) + "\n");
  return path;
}

std::vector<std::string> args(const fs::path& config, const fs::path& out, const fs::path& cache,
                              const std::string& shard = "") {
  std::vector<std::string> a = {"--config", config.string(), "--out",     out.string(),
                                "--cache",  cache.string(),  "--threads", "2",
                                "--quiet"};
  if (!shard.empty()) a.insert(a.end(), {"--shard", shard});
  return a;
}

std::vector<std::string> merge_args(const fs::path& config, const fs::path& out) {
  return {"merge", "--config", config.string(), "--out", out.string(), "--quiet"};
}

void expect_ok(const ProcessResult& r, const std::string& what) {
  EXPECT_EQ(r.exit_code, 0) << what << " stderr:\n" << r.err;
}

// summary.json without the execution figures (timings, threads, cache use).
json summary_figures(const fs::path& out) {
  json summary = read_json(out / "summary.json");
  for (const char* key : {"timings_seconds", "extractions", "cache_hits", "threads"}) {
    summary.erase(key);
  }
  return summary;
}

// The merged tree minus shards/ (the inputs of the merge) must equal the single run's tree.
void expect_merge_equals_single(const fs::path& single, const fs::path& merged) {
  std::vector<std::string> ignored = {"summary.json"};
  for (const auto& [name, bytes] : tree_contents(merged)) {
    if (name.rfind("shards/", 0) == 0) ignored.push_back(name);
  }
  EXPECT_TRUE(same_outputs(single, merged, ignored));
  EXPECT_EQ(summary_figures(single), summary_figures(merged));
}

TEST(E2eShard, ThreeShardsAndMergeWriteTheSingleRunBytes) {
  REQUIRE_ZOO(meshes);
  TempDir dir("shard3");
  const fs::path config = write_config(dir, meshes);
  const fs::path logs = dir / "logs";
  expect_ok(run_evbatch(args(config, dir / "single", dir / "cache"), logs), "single run");

  // Every pair runs in exactly one shard; each shard prepares only the models its pairs need
  // (and the model in no pair in one of them).
  std::multiset<int> pair_indices;
  std::multiset<std::string> prepared;
  for (int k = 1; k <= 3; ++k) {
    const std::string shard = std::to_string(k) + "/3";
    expect_ok(run_evbatch(args(config, dir / "sharded", dir / "cache", shard), logs), shard);
    const json manifest = read_json(dir / "sharded" / "shards" / (std::to_string(k) + "-of-3") / "shard.json");
    EXPECT_EQ(manifest.at("shard").get<int>(), k);
    EXPECT_EQ(manifest.at("shards").get<int>(), 3);
    // The shard's pairs are in its database, for the merge.
    const fs::path db = dir / "sharded" / "shards" / (std::to_string(k) + "-of-3") / "results.sqlite";
    std::set<std::string> needed;
    for (const std::string& id : query_db(db, "SELECT pair_id FROM pairs")) pair_indices.insert(std::stoi(id));
    for (const std::string& id : query_db(db, "SELECT a FROM pairs UNION SELECT b FROM pairs")) needed.insert(id);
    EXPECT_EQ(manifest.at("pairs").get<int>(), static_cast<int>(query_db(db, "SELECT pair_id FROM pairs").size()));
    std::set<std::string> models;
    for (const json& m : manifest.at("models")) models.insert(m.at("id").get<std::string>());
    for (const std::string& id : models) prepared.insert(id);
    for (const std::string& id : needed) EXPECT_EQ(models.count(id), 1u) << shard << " lacks " << id;
    for (const std::string& id : models) {
      EXPECT_TRUE(needed.count(id) == 1 || id == "lonely_cow") << shard << " prepares " << id;
    }
  }
  // 4 quadrupeds: 6 pairs (3 with the torn mesh), each in one shard, 2 per shard.
  EXPECT_EQ(pair_indices, (std::multiset<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_EQ(prepared.count("lonely_cow"), 1u);
  EXPECT_FALSE(fs::exists(dir / "sharded" / "summary.json")) << "a shard wrote the run summary";

  expect_ok(run_evbatch(merge_args(config, dir / "sharded"), logs), "merge");
  expect_merge_equals_single(dir / "single", dir / "sharded");
  const json summary = read_json(dir / "sharded" / "summary.json");
  EXPECT_EQ(summary.at("pairs").get<int>(), 6);
  EXPECT_EQ(summary.at("pairs_matched").get<int>(), 3);
  EXPECT_EQ(summary.at("failed_pairs").size(), 3u);
  EXPECT_EQ(summary.at("models").get<int>(), 5);

  // Merging again (idempotent) gives the same bytes.
  expect_ok(run_evbatch(merge_args(config, dir / "sharded"), logs), "second merge");
  expect_merge_equals_single(dir / "single", dir / "sharded");
}

// Above outputs.pair_files_max_models the shards write no pair files: the merge takes every pair
// from the shards' databases and writes what the single run without pair files writes. A damaged
// shard database is an error naming the shard and the file.
TEST(E2eShard, WithoutPairFilesTheMergeReadsTheShardDatabases) {
  REQUIRE_ZOO(meshes);
  TempDir dir("shard-db");
  const fs::path config = write_config(dir, meshes);
  json without = read_json(config);
  without["outputs"] = {{"pair_files_max_models", 2}};  // the run has five models
  write_bytes(config, without.dump(2) + "\n");
  const fs::path logs = dir / "logs";
  expect_ok(run_evbatch(args(config, dir / "single", dir / "cache"), logs), "single run");
  for (int k = 1; k <= 2; ++k) {
    const std::string shard = std::to_string(k) + "/2";
    expect_ok(run_evbatch(args(config, dir / "sharded", dir / "cache", shard), logs), shard);
    EXPECT_FALSE(fs::exists(dir / "sharded" / "shards" / (std::to_string(k) + "-of-2") / "pairs"));
  }
  expect_ok(run_evbatch(merge_args(config, dir / "sharded"), logs), "merge");
  expect_merge_equals_single(dir / "single", dir / "sharded");
  EXPECT_FALSE(fs::exists(dir / "sharded" / "pairs"));
  EXPECT_EQ(query_db(dir / "sharded" / "results.sqlite", "SELECT COUNT(*) FROM pairs"),
            std::vector<std::string>{"6"});

  const fs::path damaged = dir / "sharded" / "shards" / "2-of-2" / "results.sqlite";
  std::string bytes = read_bytes(damaged);
  ASSERT_GT(bytes.size(), 8192u);
  bytes.replace(4096, 4096, std::string(4096, '\x5a'));
  write_bytes(damaged, bytes);
  const ProcessResult r = run_evbatch(merge_args(config, dir / "sharded"), logs);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("shard 2/2"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(damaged.string()), std::string::npos) << r.err;
}

std::vector<std::string> collect_args(const fs::path& config, const fs::path& out, const std::string& shard) {
  return {"collect", "--config", config.string(), "--out", out.string(), "--shard", shard, "--quiet"};
}

// `evbatch collect --shard K/N` runs the collection stage for shard K's pairs once all shards
// are done; a merge of shards that all ran it takes their answers, and a merge whose shards'
// answers do not fit (other collection options, a shard run again since, other pairs) runs the
// stage itself. Either way the merged outputs are the single run's.
TEST(E2eShard, CollectInTheShardsThenMergeWritesTheSingleRunBytes) {
  REQUIRE_ZOO(meshes);
  TempDir dir("shard-collect");
  const fs::path config = write_config(dir, meshes);
  json without = read_json(config);
  without["outputs"] = {{"pair_files_max_models", 2}};
  write_bytes(config, without.dump(2) + "\n");
  const fs::path logs = dir / "logs", out = dir / "sharded";
  expect_ok(run_evbatch(args(config, dir / "single", dir / "cache"), logs), "single run");
  expect_ok(run_evbatch(args(config, out, dir / "cache", "1/2"), logs), "shard 1/2");

  // Before every shard is done: an error naming the missing one.
  ProcessResult r = run_evbatch(collect_args(config, out, "1/2"), logs);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("shard 2/2"), std::string::npos) << r.err;
  EXPECT_FALSE(read_json(out / "shards" / "1-of-2" / "shard.json").contains("collection"));

  expect_ok(run_evbatch(args(config, out, dir / "cache", "2/2"), logs), "shard 2/2");
  int answers = 0;
  for (const std::string k : {"1", "2"}) {
    expect_ok(run_evbatch(collect_args(config, out, k + "/2"), logs), "collect " + k + "/2");
    const fs::path shard = out / "shards" / (k + "-of-2");
    const json manifest = read_json(shard / "shard.json");
    ASSERT_TRUE(manifest.contains("collection")) << manifest.dump();
    EXPECT_EQ(manifest.at("collection").at("pairs").get<int>(),
              std::stoi(query_db(shard / "results.sqlite", "SELECT COUNT(*) FROM pairs WHERE ok = 1").at(0)));
    answers += std::stoi(query_db(shard / "results.sqlite",
                                  "SELECT COUNT(*) FROM pair_count_details WHERE method = 'collection_consistency'").at(0));
  }
  EXPECT_GT(answers, 0);
  r = run_evbatch({"merge", "--config", config.string(), "--out", out.string()}, logs);
  expect_ok(r, "merge");
  EXPECT_EQ(r.err.find("running the collection stage here"), std::string::npos) << r.err;
  expect_merge_equals_single(dir / "single", out);

  // Shard answers made from other pairs (their recorded inputs edited): the merge runs the stage.
  const fs::path manifest_path = out / "shards" / "1-of-2" / "shard.json";
  json edited = read_json(manifest_path);
  edited["collection"]["inputs"] = "0123456789abcdef";
  write_bytes(manifest_path, edited.dump(1) + "\n");
  r = run_evbatch({"merge", "--config", config.string(), "--out", out.string()}, logs);
  expect_ok(r, "merge with foreign answers");
  EXPECT_NE(r.err.find("running the collection stage here"), std::string::npos) << r.err;
  expect_merge_equals_single(dir / "single", out);

  // Other collection options than the shards' answers were made with: the stage runs in the
  // merge with the new options (the shards stay valid: their pairs do not depend on them).
  json other = without;
  other["collection"] = {{"direct_weight", 3}, {"min_support", 3}};
  const fs::path other_config = dir / "other.json";
  write_bytes(other_config, other.dump(2) + "\n");
  expect_ok(run_evbatch(args(other_config, dir / "single-other", dir / "cache"), logs), "single run, other options");
  expect_ok(run_evbatch(merge_args(other_config, out), logs), "merge, other options");
  expect_merge_equals_single(dir / "single-other", out);

  // A shard run again (its answers gone): the merge runs the stage.
  expect_ok(run_evbatch(args(config, out, dir / "cache", "2/2"), logs), "shard 2/2 again");
  EXPECT_FALSE(read_json(out / "shards" / "2-of-2" / "shard.json").contains("collection"));
  expect_ok(run_evbatch(merge_args(config, out), logs), "merge after a shard ran again");
  expect_merge_equals_single(dir / "single", out);

  // A bad --shard is a usage error.
  r = run_evbatch(collect_args(config, out, "3/2"), logs);
  EXPECT_EQ(r.exit_code, 2) << r.err;
}

TEST(E2eShard, MissingOrIncompleteShardIsANamedError) {
  REQUIRE_ZOO(meshes);
  TempDir dir("shardmissing");
  const fs::path config = write_config(dir, meshes);
  const fs::path out = dir / "out", logs = dir / "logs";
  expect_ok(run_evbatch(args(config, out, dir / "cache", "1/3"), logs), "shard 1/3");
  expect_ok(run_evbatch(args(config, out, dir / "cache", "3/3"), logs), "shard 3/3");

  ProcessResult r = run_evbatch(merge_args(config, out), logs);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("shard 2/3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find((out / "shards" / "2-of-3").string()), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("shard 1/3"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));

  // A shard that did not finish (no shard.json) is named as well.
  expect_ok(run_evbatch(args(config, out, dir / "cache", "2/3"), logs), "shard 2/3");
  fs::remove(out / "shards" / "3-of-3" / "shard.json");
  r = run_evbatch(merge_args(config, out), logs);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("shard 3/3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("did not finish"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));

  // A shard made with other options is refused, naming it.
  expect_ok(run_evbatch(args(config, out, dir / "cache", "3/3"), logs), "shard 3/3 again");
  json other = read_json(config);
  other["eval"] = {{"tau", 0.2}};
  const fs::path other_config = dir / "other.json";
  write_bytes(other_config, other.dump(2) + "\n");
  r = run_evbatch(merge_args(other_config, out), logs);
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.err.find("shard 1/3"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("another config"), std::string::npos) << r.err;

  // Now complete: the merge succeeds.
  expect_ok(run_evbatch(merge_args(config, out), logs), "merge");
  EXPECT_TRUE(fs::is_regular_file(out / "summary.json"));

  // A bad --shard is a usage error.
  for (const std::string bad : {"0/3", "4/3", "3", "a/b"}) {
    r = run_evbatch(args(config, dir / "bad", dir / "cache", bad), logs);
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
  }
}

TEST(E2eShard, ConcurrentShardsShareOneCache) {
  REQUIRE_ZOO(meshes);
  TempDir dir("shardcache");
  const fs::path config = write_config(dir, meshes);
  const fs::path logs = dir / "logs", cache = dir / "shared-cache";
  expect_ok(run_evbatch(args(config, dir / "single", dir / "own-cache"), logs), "single run");

  // Both shards start on an empty cache at once and need models in common (both extract them).
  RunningEvbatch one(args(config, dir / "sharded", cache, "1/2"), logs);
  RunningEvbatch two(args(config, dir / "sharded", cache, "2/2"), logs);
  const ProcessResult r1 = one.wait(), r2 = two.wait();
  expect_ok(r1, "shard 1/2");
  expect_ok(r2, "shard 2/2");
  auto prepared_by = [&](const std::string& shard) {
    const json manifest = read_json(dir / "sharded" / "shards" / shard / "shard.json");
    std::set<std::string> ids;
    for (const json& m : manifest.at("models")) ids.insert(m.at("id").get<std::string>());
    return ids;
  };
  const std::set<std::string> models1 = prepared_by("1-of-2"), models2 = prepared_by("2-of-2");
  std::set<std::string> common;
  for (const std::string& id : models1) {
    if (models2.count(id) && id != "torn") common.insert(id);
  }
  EXPECT_FALSE(common.empty()) << "the shards share no model: the test shows nothing; stderr:\n"
                               << r1.err << r2.err;

  expect_ok(run_evbatch(merge_args(config, dir / "sharded"), logs), "merge");
  expect_merge_equals_single(dir / "single", dir / "sharded");

  // The shared cache is intact: a run on it extracts nothing and reports no corrupt entry.
  const ProcessResult again = run_evbatch(
      {"--config", config.string(), "--out", (dir / "again").string(), "--cache", cache.string(),
       "--threads", "2"},
      logs);
  expect_ok(again, "cached run");
  const json summary = read_json(dir / "again" / "summary.json");
  // Only the torn mesh is tried again (failures are not cached); cow (twice: lonely_cow),
  // elephant and triceratops come from the cache.
  EXPECT_EQ(summary.at("extractions").get<int>(), 1);
  EXPECT_EQ(summary.at("cache_hits").get<int>(), 4);
  EXPECT_EQ(again.err.find("recomputed"), std::string::npos) << again.err;
  expect_merge_equals_single(dir / "single", dir / "again");
}

}  // namespace
}  // namespace evbatch::e2e
