// End-to-end batch runs of the evbatch binary on real meshes:
// outputs and the summary, the skeleton cache, broken inputs, kill-and-resume, thread-count
// independence and a corrupt cache entry. Skips when the meshes are absent.

#include <gtest/gtest.h>

#include <fstream>
#include <signal.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <functional>
#include <numeric>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "e2e_support.h"

namespace evbatch::e2e {
namespace {

using nlohmann::json;

// The three small zoo quadrupeds (about 3k vertices each) with their hand-placed landmarks.
const std::vector<std::string> kZooModels = {"cow", "elephant", "triceratops"};

json zoo_models(const fs::path& meshes) {
  json models = json::array();
  for (const std::string& id : kZooModels) {
    models.push_back(model_entry(id, meshes / (id + ".off"), zoo_landmarks(id), "quadruped"));
  }
  return models;
}

// Runs the batch and expects exit 0; returns the run's summary.json.
json run_ok(const std::vector<std::string>& args, const fs::path& scratch, const fs::path& out_dir,
            ProcessResult* result = nullptr) {
  const ProcessResult r = run_evbatch(args, scratch);
  if (result) *result = r;
  EXPECT_EQ(r.exit_code, 0) << "stderr:\n" << r.err;
  if (!fs::is_regular_file(out_dir / "summary.json")) {
    ADD_FAILURE() << "no summary.json in " << out_dir << "; stderr:\n" << r.err;
    return json::object();
  }
  // summary.json is renamed into place after the report: no staged copy is left behind.
  EXPECT_FALSE(fs::exists(out_dir / "summary.json.staged"));
  return read_json(out_dir / "summary.json");
}

std::vector<std::string> run_args(const fs::path& config, const fs::path& out,
                                  const fs::path& cache, int threads) {
  return {"--config",  config.string(),         "--out",  out.string(), "--cache", cache.string(),
          "--threads", std::to_string(threads), "--quiet"};
}

// Complete files named *<suffix> anywhere under `dir` (temporaries end otherwise).
int count_files(const fs::path& dir, const std::string& suffix) {
  int n = 0;
  std::error_code error;
  for (fs::recursive_directory_iterator it(dir, error), end; !error && it != end;
       it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      ++n;
    }
  }
  return n;
}

std::set<std::string> files_in(const fs::path& dir) {
  std::set<std::string> names;
  if (!fs::is_directory(dir)) return names;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.is_regular_file()) names.insert(e.path().filename().string());
  }
  return names;
}

// The summary without what may differ between equivalent runs (timings, cache use, threads).
json summary_figures(json summary) {
  for (const char* key :
       {"timings_seconds", "extractions", "cache_hits", "threads", "pairs_resumed"}) {
    summary.erase(key);
  }
  return summary;
}

void expect_counts_shape(const json& counts, const std::string& where) {
  SCOPED_TRACE(where);
  for (const char* key : {"precision", "recall", "strict_precision", "correct", "judged",
                          "returned", "ground_truth", "pairs"}) {
    EXPECT_TRUE(counts.contains(key)) << "missing " << key << " in " << counts.dump();
  }
  const long correct = counts.value("correct", -1L), judged = counts.value("judged", -1L);
  const long returned = counts.value("returned", -1L), truth = counts.value("ground_truth", -1L);
  EXPECT_GE(correct, 0);
  EXPECT_LE(correct, judged);
  EXPECT_LE(judged, returned);
  if (judged > 0) {
    EXPECT_DOUBLE_EQ(counts.at("precision").get<double>(), static_cast<double>(correct) / judged);
  }
  if (truth > 0) {
    EXPECT_DOUBLE_EQ(counts.at("recall").get<double>(), static_cast<double>(correct) / truth);
  }
}

TEST(E2eRun, SmallZooRunAndCachedRerun) {
  REQUIRE_ZOO(meshes);
  TempDir dir("zoo");
  const fs::path config = write_run_config(dir.path(), zoo_models(meshes), "zoo-e2e");
  const fs::path out = dir / "out", cache = dir / "cache";
  const json summary = run_ok(run_args(config, out, cache, 2), dir / "logs", out);
  ASSERT_FALSE(summary.empty());

  // Required summary keys and their consistency.
  expect_counts_shape(summary, "summary");
  for (const char* key :
       {"models", "failed_models", "extractions", "cache_hits", "methods", "classes"}) {
    EXPECT_TRUE(summary.contains(key)) << "summary.json lacks " << key;
  }
  EXPECT_EQ(summary.at("models").get<int>(), 3);
  EXPECT_EQ(summary.at("pairs").get<int>(), 3);
  EXPECT_TRUE(summary.at("failed_models").empty()) << summary.at("failed_models").dump();
  EXPECT_EQ(summary.at("extractions").get<int>(), 3);  // a fresh cache
  EXPECT_EQ(summary.at("cache_hits").get<int>(), 0);
  EXPECT_GT(summary.at("ground_truth").get<long>(), 0);  // the zoo models have landmarks
  for (const char* method : {"electors_voting", "best_elector", "assignment"}) {
    ASSERT_TRUE(summary.at("methods").contains(method)) << method;
    expect_counts_shape(summary.at("methods").at(method), method);
  }
  // The top-level figures are the collection stage's (on by default), also under methods.
  ASSERT_EQ(summary.at("method"), "collection_consistency");
  ASSERT_TRUE(summary.at("methods").contains("collection_consistency"));
  for (const char* key : {"correct", "judged", "returned", "ground_truth", "precision", "recall"}) {
    EXPECT_EQ(summary.at("methods").at("collection_consistency").at(key), summary.at(key)) << key;
  }
  ASSERT_TRUE(summary.at("classes").contains("quadruped|quadruped"))
      << summary.at("classes").dump();
  EXPECT_EQ(summary.at("classes").at("quadruped|quadruped").at("collection_consistency").at("correct"),
            summary.at("correct"));
  // collection.json: one entry per pair, its counts adding up to the summary's.
  const json collection = read_json(out / "collection.json");
  ASSERT_EQ(collection.at("pairs").size(), 3u);
  long collection_correct = 0, collection_judged = 0;
  for (const json& entry : collection.at("pairs")) {
    collection_correct += entry.at("counts").at("correct").get<long>();
    collection_judged += entry.at("counts").at("judged").get<long>();
  }
  EXPECT_EQ(collection_correct, summary.at("correct").get<long>());
  EXPECT_EQ(collection_judged, summary.at("judged").get<long>());

  // One pair file per pair, <A>__<B>.json with A < B, and their counts add up to the summary's.
  const std::set<std::string> pair_files = files_in(out / "pairs");
  EXPECT_EQ(pair_files, (std::set<std::string>{"cow__elephant.json", "cow__triceratops.json",
                                               "elephant__triceratops.json"}));
  long correct = 0, judged = 0, returned = 0;
  for (const std::string& name : pair_files) {
    const std::string a = name.substr(0, name.find("__"));
    const std::string b = name.substr(name.find("__") + 2, name.size() - name.find("__") - 2 - 5);
    EXPECT_LT(a, b) << name;
    const json pair = read_json(out / "pairs" / name);
    EXPECT_EQ(pair.at("a").at("id"), a);
    EXPECT_EQ(pair.at("b").at("id"), b);
    const json& counts = pair.at("methods").at("electors_voting").at("counts");
    correct += counts.at("correct").get<long>();
    judged += counts.at("judged").get<long>();
    returned += counts.at("returned").get<long>();
  }
  const json& pairwise = summary.at("methods").at("electors_voting");
  EXPECT_EQ(correct, pairwise.at("correct").get<long>());
  EXPECT_EQ(judged, pairwise.at("judged").get<long>());
  EXPECT_EQ(returned, pairwise.at("returned").get<long>());

  // Tables and per-model exports.
  for (const char* table :
       {"methods.md", "methods.csv", "classes.md", "classes.csv", "levels.md", "levels.csv",
        "pairs.csv", "pairs_electors_voting.md", "pairs_best_elector.md", "pairs_assignment.md"}) {
    EXPECT_TRUE(fs::is_regular_file(out / "tables" / table)) << table;
    if (fs::is_regular_file(out / "tables" / table)) {
      EXPECT_GT(fs::file_size(out / "tables" / table), 0u) << table;
    }
  }
  EXPECT_TRUE(fs::is_regular_file(out / "models.json"));
  for (const std::string& id : kZooModels) {
    EXPECT_TRUE(fs::is_regular_file(out / "skeletons" / (id + ".json"))) << id;
    EXPECT_TRUE(fs::is_regular_file(out / "skeletons" / (id + ".obj"))) << id;
  }

  // A second run with the same cache extracts nothing and writes the same bytes.
  fs::rename(out, dir / "first");
  const json again = run_ok(run_args(config, out, cache, 2), dir / "logs", out);
  ASSERT_FALSE(again.empty());
  EXPECT_EQ(again.at("extractions").get<int>(), 0);
  EXPECT_EQ(again.at("cache_hits").get<int>(), 3);
  EXPECT_TRUE(same_outputs(dir / "first", out));
  EXPECT_EQ(summary_figures(again), summary_figures(summary));
}

// Above outputs.pair_files_max_models the run writes no pair files, no collection.json, no
// tables/pairs.csv and no pair pages, and the same results.sqlite and other tables; --resume then
// takes every pair from results.sqlite.
TEST(E2eRun, WithoutPairFilesTheDatabaseAndTablesAreTheSame) {
  REQUIRE_ZOO(meshes);
  TempDir dir("no-pair-files");
  const fs::path with = write_run_config(dir.path(), zoo_models(meshes), "zoo-e2e");
  json config = read_json(with);
  config["outputs"] = {{"pair_files_max_models", 2}};  // the run has three models
  const fs::path without = dir / "without.json";
  write_bytes(without, config.dump(1));
  const fs::path cache = dir / "cache";
  (void)run_ok(run_args(with, dir / "a", cache, 2), dir / "logs", dir / "a");
  (void)run_ok(run_args(without, dir / "b", cache, 2), dir / "logs", dir / "b");
  EXPECT_EQ(count_files(dir / "a" / "pairs", ".json"), 3);
  EXPECT_FALSE(fs::exists(dir / "b" / "pairs"));
  EXPECT_FALSE(fs::exists(dir / "b" / "report" / "pairs"));
  EXPECT_TRUE(fs::exists(dir / "b" / "report" / "index.html"));
  EXPECT_FALSE(fs::exists(dir / "b" / "collection.json"));  // a per-pair file too
  EXPECT_TRUE(fs::exists(dir / "a" / "tables" / "pairs.csv"));
  EXPECT_FALSE(fs::exists(dir / "b" / "tables" / "pairs.csv"));  // per pair: in results.sqlite
  std::vector<std::string> same = {"results.sqlite", "models.json"};
  for (const std::string& table : files_in(dir / "a" / "tables")) {
    if (table != "pairs.csv") same.push_back("tables/" + table);
  }
  EXPECT_GT(same.size(), 10u);
  for (const std::string& name : same) {
    EXPECT_EQ(read_bytes(dir / "a" / name), read_bytes(dir / "b" / name)) << name;
  }
  std::vector<std::string> resume = run_args(without, dir / "b", cache, 1);
  resume.push_back("--resume");
  const json resumed = run_ok(resume, dir / "logs", dir / "b");
  EXPECT_EQ(resumed.value("pairs_resumed", -1), 3);
  EXPECT_EQ(read_bytes(dir / "a" / "results.sqlite"), read_bytes(dir / "b" / "results.sqlite"));
  // A model added second: the three pairs are reused under their new pair ids, the new model's
  // three are matched, and the outputs are those of a fresh run of the four models.
  json models = config.at("models");
  json again = models.at(0);
  again["id"] = "cow_again";
  models.insert(models.begin() + 1, again);
  config["models"] = models;
  write_bytes(without, config.dump(1));
  const json grown = run_ok(resume, dir / "logs", dir / "b");
  EXPECT_EQ(grown.value("pairs_resumed", -1), 3);
  (void)run_ok(run_args(without, dir / "c", cache, 2), dir / "logs", dir / "c");
  for (const std::string& name : same) {
    EXPECT_EQ(read_bytes(dir / "c" / name), read_bytes(dir / "b" / name)) << name;
  }
  // And removed again: its three stored pairs are the run's no more, so they are dropped before
  // the outputs are made from the database, which are those of the first run again.
  models.erase(models.begin() + 1);
  config["models"] = models;
  write_bytes(without, config.dump(1));
  const json shrunk = run_ok(resume, dir / "logs", dir / "b");
  EXPECT_EQ(shrunk.value("pairs_resumed", -1), 3);
  EXPECT_EQ(shrunk.value("pairs", -1), 3);
  for (const std::string& name : same) {
    EXPECT_EQ(read_bytes(dir / "a" / name), read_bytes(dir / "b" / name)) << name;
  }
  models.insert(models.begin() + 1, again);
  config["models"] = models;
  // Other options: every pair's inputs changed, so none is reused, and the database holds only
  // the new pairs.
  config["eval"] = {{"tau", 0.2}};
  write_bytes(without, config.dump(1));
  const json changed = run_ok(resume, dir / "logs", dir / "b");
  EXPECT_EQ(changed.value("pairs_resumed", -1), 0);
  EXPECT_EQ(query_db(dir / "b" / "results.sqlite", "SELECT COUNT(*) FROM pairs"),
            std::vector<std::string>{"6"});
  EXPECT_EQ(query_db(dir / "b" / "results.sqlite", "SELECT COUNT(*) FROM pairs WHERE pair_id < 0"),
            std::vector<std::string>{"0"});
  // A damaged database is named, and the resumed run matches every pair again.
  const std::string finished = read_bytes(dir / "b" / "results.sqlite");
  std::string damaged = finished;
  ASSERT_GT(damaged.size(), 8192u);
  damaged.replace(4096, 4096, std::string(4096, '\x5a'));
  write_bytes(dir / "b" / "results.sqlite", damaged);
  ProcessResult r;
  const json repaired = run_ok(resume, dir / "logs", dir / "b", &r);  // warnings show when quiet
  EXPECT_EQ(repaired.value("pairs_resumed", -1), 0);
  EXPECT_NE(r.err.find("warning: " + (dir / "b" / "results.sqlite").string() + ": "), std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("matched again"), std::string::npos) << r.err;
  EXPECT_EQ(read_bytes(dir / "b" / "results.sqlite"), finished);
}

// Two of the small zoo quadrupeds with their landmarks.
json cow_and_triceratops(const fs::path& meshes) {
  return json::array(
      {model_entry("cow", meshes / "cow.off", zoo_landmarks("cow"), "quadruped"),
       model_entry("triceratops", meshes / "triceratops.off", zoo_landmarks("triceratops"),
                   "quadruped")});
}

// Writes `mesh` (an OFF file: "OFF", counts, vertices, triangles) to `out` with its vertices
// permuted, its triangles shuffled and each triangle's corners rotated, all drawn from `seed`,
// and `landmarks` to `landmarks_out` with their vertex indices renumbered to match. The same
// surface in another file's order.
void write_relisted(const fs::path& mesh, const fs::path& landmarks, unsigned seed,
                    const fs::path& out, const fs::path& landmarks_out) {
  std::istringstream in(read_bytes(mesh));
  std::string header;
  std::size_t vertices = 0, faces = 0, edges = 0;
  in >> header >> vertices >> faces >> edges;
  ASSERT_EQ(header, "OFF") << mesh;
  std::vector<std::string> points(vertices);
  for (auto& p : points) {
    std::string x, y, z;
    in >> x >> y >> z;
    p = x + " " + y + " " + z;
  }
  std::vector<std::array<int, 3>> triangles(faces);
  for (auto& t : triangles) {
    int corners = 0;
    in >> corners >> t[0] >> t[1] >> t[2];
    ASSERT_EQ(corners, 3) << mesh;
  }
  ASSERT_TRUE(in) << mesh;
  std::mt19937 random(seed);
  std::vector<int> index(vertices);
  std::iota(index.begin(), index.end(), 0);
  std::shuffle(index.begin(), index.end(), random);  // index[v]: v's number in the new file
  std::vector<std::string> listed(vertices);
  for (std::size_t v = 0; v < vertices; ++v) listed[index[v]] = points[v];
  for (auto& t : triangles) {
    for (int& v : t) v = index[v];
    std::rotate(t.begin(), t.begin() + static_cast<int>(random() % 3), t.end());
  }
  std::shuffle(triangles.begin(), triangles.end(), random);
  std::ostringstream off;
  off << "OFF\n" << vertices << " " << faces << " 0\n";
  for (const auto& p : listed) off << p << "\n";
  for (const auto& t : triangles) off << "3 " << t[0] << " " << t[1] << " " << t[2] << "\n";
  write_bytes(out, off.str());
  json marks = read_json(landmarks);
  for (json& mark : marks.at("landmarks")) {
    if (mark.contains("vertex")) mark["vertex"] = index.at(mark.at("vertex").get<std::size_t>());
  }
  marks["mesh"] = out.filename().string();
  write_bytes(landmarks_out, marks.dump(2) + "\n");
}

// The same meshes written in another order (another tool's export) give the same answers: the
// extraction works on each mesh's canonical order, and vertex landmarks follow the file.
TEST(E2eRun, TheSameMeshesInAnotherFileOrderGiveTheSameAnswers) {
  REQUIRE_ZOO(meshes);
  TempDir dir("relisted");
  const json models = cow_and_triceratops(meshes);
  json relisted = json::array();
  for (const std::string id : {"cow", "triceratops"}) {
    const fs::path mesh = dir / (id + "_relisted.off");
    const fs::path marks = dir / (id + "_relisted.landmarks.json");
    write_relisted(meshes / (id + ".off"), zoo_landmarks(id), 7, mesh, marks);
    relisted.push_back(model_entry(id, mesh, marks, "quadruped"));
  }
  const fs::path as_given = write_run_config(dir.path(), models, "given");
  const fs::path other = dir / "relisted.json";
  json config = read_json(as_given);
  config["models"] = relisted;
  write_bytes(other, config.dump(2) + "\n");

  const json a = run_ok(run_args(as_given, dir / "a", dir / "cache", 2), dir / "logs", dir / "a");
  const json b = run_ok(run_args(other, dir / "b", dir / "cache", 2), dir / "logs", dir / "b");
  ASSERT_FALSE(a.empty());
  ASSERT_FALSE(b.empty());
  EXPECT_EQ(b.at("extractions").get<int>(), 2);  // other files: extracted afresh, not from the cache
  EXPECT_EQ(read_bytes(dir / "a" / "collection.json"), read_bytes(dir / "b" / "collection.json"));
  for (const std::string id : {"cow", "triceratops"}) {
    const json sa = read_json(dir / "a" / "skeletons" / (id + ".json"));
    const json sb = read_json(dir / "b" / "skeletons" / (id + ".json"));
    EXPECT_EQ(sa.at("labels"), sb.at("labels")) << id;
    EXPECT_EQ(sa.at("features"), sb.at("features")) << id;
    EXPECT_EQ(sa.at("skeleton").at("nodes"), sb.at("skeleton").at("nodes")) << id;
    EXPECT_EQ(sa.at("skeleton").at("edges"), sb.at("skeleton").at("edges")) << id;
  }
}

// Skeletons do not depend on the executable (MCF's order is heap-independent), so the cache key
// holds no executable hash: another build, here a copy of the binary with other bytes, reuses
// every cached skeleton and writes the same outputs.
TEST(E2eRun, ARebuiltBinaryReusesTheSkeletonCache) {
  REQUIRE_ZOO(meshes);
  TempDir dir("rebuilt");
  const json models = cow_and_triceratops(meshes);
  const fs::path config = write_run_config(dir.path(), models, "rebuilt");
  const fs::path cache = dir / "cache";
  const json first = run_ok(run_args(config, dir / "first", cache, 2), dir / "logs", dir / "first");
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.at("extractions").get<int>(), 2);

  const fs::path rebuilt = dir / "evbatch-rebuilt";
  fs::copy_file(evbatch_binary(), rebuilt);
  {
    std::ofstream append(rebuilt, std::ios::binary | std::ios::app);
    append << "a different build";
  }
  fs::permissions(rebuilt, fs::perms::owner_all, fs::perm_options::add);
  ASSERT_NE(read_bytes(rebuilt), read_bytes(evbatch_binary()));
  const ProcessResult r =
      run_evbatch(run_args(config, dir / "second", cache, 2), dir / "logs", rebuilt.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json second = read_json(dir / "second" / "summary.json");
  EXPECT_EQ(second.at("extractions").get<int>(), 0);
  EXPECT_EQ(second.at("cache_hits").get<int>(), 2);
  EXPECT_TRUE(same_outputs(dir / "first", dir / "second"));
}

TEST(E2eRun, ConsensusRunsAreCachedEachAndRunZeroIsTheSingleRun) {
  REQUIRE_ZOO(meshes);
  TempDir dir("consensus");
  const json models = cow_and_triceratops(meshes);
  const fs::path single = write_run_config(dir.path(), models, "consensus");
  json config = read_json(single);
  config["skeleton"] = {{"consensus_runs", 3}};
  const fs::path three = dir / "three.json";
  write_bytes(three, config.dump(2) + "\n");
  const fs::path cache = dir / "cache";

  const json first = run_ok(run_args(three, dir / "three", cache, 2), dir / "logs", dir / "three");
  ASSERT_FALSE(first.empty());
  EXPECT_EQ(first.at("extractions").get<int>(), 2);  // models extracted, each three times
  EXPECT_EQ(count_files(cache, ".skel"), 6);
  std::vector<int> chosen;
  for (const json& m : read_json(dir / "three" / "models.json")) {
    SCOPED_TRACE(m.at("id").get<std::string>());
    const json& c = m.at("extraction").at("consensus");
    EXPECT_EQ(c.at("runs"), 3);
    EXPECT_EQ(c.at("kept_runs"), json::array({0, 1, 2}));
    EXPECT_TRUE(c.at("failed_runs").empty());
    const json& d = c.at("disagreement");
    ASSERT_EQ(d.size(), 3u);
    std::vector<int> total(3, 0);
    for (int i = 0; i < 3; ++i) {
      EXPECT_EQ(d[i][i], 0);
      for (int j = 0; j < 3; ++j) {
        EXPECT_EQ(d[i][j], d[j][i]);
        total[i] += d[i][j].get<int>();
      }
    }
    // The chosen run has the least disagreement, the lowest such run on a tie.
    const int pick = c.at("chosen_run").get<int>();
    chosen.push_back(pick);
    EXPECT_EQ(pick, static_cast<int>(std::min_element(total.begin(), total.end()) - total.begin()));
  }

  // One run reuses run 0's cache entries and has no consensus record; a model whose consensus
  // was run 0 has the single run's skeleton, byte for byte.
  const json one = run_ok(run_args(single, dir / "one", cache, 2), dir / "logs", dir / "one");
  EXPECT_EQ(one.at("extractions").get<int>(), 0);
  const json one_models = read_json(dir / "one" / "models.json");
  for (std::size_t k = 0; k < one_models.size(); ++k) {
    const std::string id = one_models[k].at("id").get<std::string>();
    EXPECT_FALSE(one_models[k].at("extraction").contains("consensus")) << id;
    if (chosen.at(k) != 0) continue;
    EXPECT_EQ(read_bytes(dir / "one" / "skeletons" / (id + ".json")),
              read_bytes(dir / "three" / "skeletons" / (id + ".json")))
        << id;
  }

  // A rerun is all cache hits and the same outputs.
  const json again = run_ok(run_args(three, dir / "again", cache, 1), dir / "logs", dir / "again");
  EXPECT_EQ(again.at("extractions").get<int>(), 0);
  EXPECT_TRUE(same_outputs(dir / "three", dir / "again"));
}

TEST(E2eRun, BrokenMeshAndBrokenAnnotationAmongGoodModels) {
  REQUIRE_ZOO(meshes);
  TempDir dir("broken");
  // A mesh whose face list ends early, and landmarks naming a vertex the mesh does not have.
  const fs::path broken_mesh = dir / "inputs" / "torn.off";
  write_bytes(broken_mesh, "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 2");
  const fs::path broken_landmarks = dir / "inputs" / "cow_bad.landmarks.json";
  write_bytes(broken_landmarks,
              json{{"format", "evbatch.landmarks.v1"},
                   {"model", "cow_bad"},
                   {"landmarks", {{{"name", "nose"}, {"kind", "terminal"}, {"vertex", 99999999}}}}}
                  .dump());
  json models = zoo_models(meshes);
  models.push_back(model_entry("torn", broken_mesh, std::nullopt, "quadruped"));
  models.push_back(model_entry("cow_bad", meshes / "cow.off", broken_landmarks, "quadruped"));
  const fs::path config = write_run_config(dir.path(), models);
  const fs::path out = dir / "out";
  ProcessResult result;
  const json summary = run_ok(run_args(config, out, dir / "cache", 2), dir / "logs", out, &result);
  ASSERT_FALSE(summary.empty());

  EXPECT_EQ(summary.at("models").get<int>(), 5);
  EXPECT_EQ(summary.at("pairs").get<int>(), 10);
  std::map<std::string, json> failed;
  for (const json& f : summary.at("failed_models")) failed[f.at("id").get<std::string>()] = f;
  ASSERT_EQ(failed.size(), 2u) << summary.at("failed_models").dump(1);
  ASSERT_EQ(failed.count("torn"), 1u);
  ASSERT_EQ(failed.count("cow_bad"), 1u);
  const std::string torn_reason = failed["torn"].at("reason").get<std::string>();
  EXPECT_NE(torn_reason.find(broken_mesh.string()), std::string::npos) << torn_reason;
  const std::string bad_reason = failed["cow_bad"].at("reason").get<std::string>();
  EXPECT_EQ(failed["cow_bad"].at("stage"), "landmarks");
  EXPECT_NE(bad_reason.find(broken_landmarks.string()), std::string::npos) << bad_reason;
  EXPECT_NE(bad_reason.find("99999999"), std::string::npos) << bad_reason;
  EXPECT_NE(bad_reason.find("out of range"), std::string::npos) << bad_reason;
  // The failures are reported on stderr as they happen, too.
  EXPECT_NE(result.err.find("torn"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("cow_bad"), std::string::npos) << result.err;

  // The good pairs are all there; pairs with a failed model have no file and are listed.
  EXPECT_EQ(files_in(out / "pairs"),
            (std::set<std::string>{"cow__elephant.json", "cow__triceratops.json",
                                   "elephant__triceratops.json"}));
  EXPECT_EQ(summary.at("pairs_matched").get<int>(), 3);
  EXPECT_EQ(summary.at("failed_pairs").size(), 7u);
  EXPECT_EQ(summary.at("scored_pairs").get<int>(), 3);
  EXPECT_FALSE(fs::exists(out / "skeletons" / "torn.json"));
}

// Five ~5k-vertex SMAL models (about 0.7 s of extraction each, so a run lasts a few seconds), or
// the reason they cannot be used.
std::optional<std::string> five_smal_models(json& models) {
  const std::optional<fs::path> smal = smal_dir();
  if (!smal) return "SMAL_r data absent under " + std::string(EVBATCH_SHARED_DIR) + "/datasets/smal_r";
  models = json::array();
  for (const auto& [id, model_class] : std::vector<std::pair<std::string, std::string>>{
           {"cougar", "feline"}, {"cow_alph", "cow"}, {"dog2", "canine"}, {"lion3", "feline"},
           {"muybridge_101_03", "canine"}}) {
    const fs::path mesh = *smal / "meshes" / (id + ".off");
    const fs::path landmarks = *smal / "landmarks" / (id + ".landmarks.json");
    if (!fs::is_regular_file(mesh) || !fs::is_regular_file(landmarks)) return "SMAL_r model " + id + " absent";
    models.push_back(model_entry(id, mesh, landmarks, model_class));
  }
  return std::nullopt;
}

TEST(E2eRun, KillAndResumeGivesTheUninterruptedOutputs) {
  json models;
  if (const std::optional<std::string> missing = five_smal_models(models)) GTEST_SKIP() << *missing;
  TempDir dir("resume");
  const fs::path config = write_run_config(dir.path(), models, "resume-e2e");

  // The reference: one uninterrupted run.
  const fs::path reference = dir / "reference";
  const json expected =
      run_ok(run_args(config, reference, dir / "cache-ref", 1), dir / "logs", reference);
  ASSERT_FALSE(expected.empty());
  ASSERT_EQ(expected.at("pairs").get<int>(), 10);

  // Interrupted twice over: SIGKILL (to evbatch and its extraction child) (a) once the first pair
  // file is there, (b) once two skeletons are cached (mid-extraction). Then --resume.
  struct Scenario {
    const char* name;
    int resume_threads;
    std::function<bool(const fs::path& out, const fs::path& cache)> trigger;
  };
  const std::vector<Scenario> scenarios = {
      {"after the first pair file", 1,
       [](const fs::path& out, const fs::path&) {
         return count_files(out / "pairs", ".json") >= 1;
       }},
      {"after two cached skeletons", 2,
       [](const fs::path&, const fs::path& cache) { return count_files(cache, ".skel") >= 2; }}};
  for (const Scenario& scenario : scenarios) {
    SCOPED_TRACE(scenario.name);
    const std::string tag = scenario.resume_threads == 1 ? "a" : "b";
    const fs::path out = dir / ("out-" + tag), cache = dir / ("cache-" + tag);
    int pairs_at_kill = 0, skeletons_at_kill = 0;
    {
      RunningEvbatch run(run_args(config, out, cache, 1), dir / "logs");
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
      bool triggered = false;
      while (!run.exited() && std::chrono::steady_clock::now() < deadline) {
        if ((triggered = scenario.trigger(out, cache))) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      ASSERT_TRUE(triggered) << "the kill condition never held";
      run.kill_group();
      const ProcessResult killed = run.wait();
      ASSERT_EQ(killed.signal, SIGKILL)
          << "the run ended (exit " << killed.exit_code << ") before it could be killed; stderr:\n"
          << killed.err;
      pairs_at_kill = count_files(out / "pairs", ".json");
      skeletons_at_kill = count_files(cache, ".skel");
    }
    EXPECT_FALSE(fs::exists(out / "summary.json")) << "an interrupted run must not leave a summary";
    if (tag == "b") {
      ASSERT_LT(skeletons_at_kill, 5) << "killed too late to interrupt the extractions";
    } else {
      // What a kill during write_file_atomic leaves: a temporary beside the file being written.
      write_bytes(out / "pairs" / "cougar__dog2.json.tmp.99999.0", "{\"format\": \"evbatch.pa");
    }

    std::vector<std::string> args = run_args(config, out, cache, scenario.resume_threads);
    args.push_back("--resume");
    const json resumed = run_ok(args, dir / "logs", out);
    ASSERT_FALSE(resumed.empty());
    // Exactly the finished work is reused: every complete pair file, every cached skeleton.
    EXPECT_EQ(resumed.at("pairs_resumed").get<int>(), pairs_at_kill);
    EXPECT_EQ(resumed.at("cache_hits").get<int>(), skeletons_at_kill);
    EXPECT_EQ(resumed.at("extractions").get<int>(), 5 - skeletons_at_kill);
    EXPECT_TRUE(same_outputs(reference, out));
    EXPECT_EQ(summary_figures(resumed), summary_figures(expected));
    for (const char* key : {"precision", "recall", "strict_precision", "correct", "judged",
                            "returned", "ground_truth", "pairs", "methods", "classes"}) {
      EXPECT_EQ(resumed.at(key), expected.at(key)) << key;
    }
  }
}

// Without pair files a killed run's pairs are in its staging database (committed at least every
// half second): --resume continues it, reuses exactly the committed pairs, and writes the bytes of
// an uninterrupted run.
TEST(E2eRun, KillAndResumeWithoutPairFilesContinuesTheDatabase) {
  json models;
  if (const std::optional<std::string> missing = five_smal_models(models)) GTEST_SKIP() << *missing;
  TempDir dir("resume-db");
  const fs::path config = write_run_config(dir.path(), models, "resume-db-e2e");
  json without = read_json(config);
  without["outputs"] = {{"pair_files_max_models", 2}};
  write_bytes(config, without.dump(1));
  const fs::path reference = dir / "reference";
  const json expected = run_ok(run_args(config, reference, dir / "cache-ref", 1), dir / "logs", reference);
  ASSERT_FALSE(expected.empty());

  const fs::path out = dir / "out", cache = dir / "cache";
  const fs::path staging = out / "results.sqlite.staged";
  int pairs_at_kill = 0;
  {
    RunningEvbatch run(run_args(config, out, cache, 1), dir / "logs");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
    bool triggered = false;
    while (!run.exited() && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      if (fs::exists(staging) &&
          (triggered = query_db(staging, "SELECT COUNT(*) FROM pairs") != std::vector<std::string>{"0"})) {
        break;
      }
    }
    ASSERT_TRUE(triggered) << "no pair reached the database before the run ended";
    run.kill_group();
    const ProcessResult killed = run.wait();
    ASSERT_EQ(killed.signal, SIGKILL) << "the run ended before it could be killed; stderr:\n" << killed.err;
    pairs_at_kill = std::stoi(query_db(staging, "SELECT COUNT(*) FROM pairs").at(0));
  }
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  // All ten when the models were all ready before the first pair (then the kill came while the
  // outputs were written); the test with a model added above covers a mix deterministically.
  ASSERT_GT(pairs_at_kill, 0);
  std::vector<std::string> args = run_args(config, out, cache, 2);
  args.push_back("--resume");
  const json resumed = run_ok(args, dir / "logs", out);
  ASSERT_FALSE(resumed.empty());
  EXPECT_EQ(resumed.at("pairs_resumed").get<int>(), pairs_at_kill);
  EXPECT_TRUE(same_outputs(reference, out));
  EXPECT_EQ(summary_figures(resumed), summary_figures(expected));
  for (const std::string& f : {"results.sqlite.staged", "results.sqlite.staged-wal"}) {
    EXPECT_FALSE(fs::exists(out / f)) << f;
  }
}

TEST(E2eRun, OneAndTwoThreadsWriteTheSameBytes) {
  REQUIRE_ZOO(meshes);
  TempDir dir("threads");
  const fs::path config = write_run_config(dir.path(), zoo_models(meshes));
  // Separate caches: the skeletons are extracted under each thread count, too.
  const json one =
      run_ok(run_args(config, dir / "one", dir / "cache1", 1), dir / "logs", dir / "one");
  const json two =
      run_ok(run_args(config, dir / "two", dir / "cache2", 2), dir / "logs", dir / "two");
  ASSERT_FALSE(one.empty());
  ASSERT_FALSE(two.empty());
  EXPECT_EQ(one.at("threads").get<int>(), 1);
  EXPECT_EQ(two.at("threads").get<int>(), 2);
  EXPECT_EQ(one.at("extractions").get<int>(), 3);
  EXPECT_EQ(two.at("extractions").get<int>(), 3);
  EXPECT_TRUE(same_outputs(dir / "one", dir / "two"));
  EXPECT_EQ(summary_figures(one), summary_figures(two));
  // The caches hold the same skeletons: the entries' payloads agree except for their timings.
  auto payloads = [](const fs::path& cache) {
    std::map<std::string, json> entries;
    for (const auto& [name, bytes] : tree_contents(cache)) {
      if (name.size() < 5 || name.substr(name.size() - 5) != ".skel") continue;
      json payload = json::parse(bytes.substr(bytes.find('\n') + 1));
      payload.erase("seconds");
      entries[name] = payload;
    }
    return entries;
  };
  const std::map<std::string, json> c1 = payloads(dir / "cache1"), c2 = payloads(dir / "cache2");
  EXPECT_EQ(c1.size(), 3u);
  EXPECT_TRUE(c1 == c2) << "skeleton cache entries differ between 1 and 2 threads";
}

TEST(E2eRun, CorruptCacheEntryIsReportedAndRecomputed) {
  REQUIRE_ZOO(meshes);
  TempDir dir("corrupt");
  const fs::path config = write_run_config(dir.path(), zoo_models(meshes));
  const fs::path cache = dir / "cache";
  const json first = run_ok(run_args(config, dir / "first", cache, 2), dir / "logs", dir / "first");
  ASSERT_FALSE(first.empty());

  // The elephant's entry: cache_dir/<2 hex>/<key>.skel, the key from models.json.
  std::string key;
  for (const json& m : read_json(dir / "first" / "models.json")) {
    if (m.at("id") == "elephant") key = m.at("skeleton_cache_key").get<std::string>();
  }
  ASSERT_EQ(key.size(), 32u);
  const fs::path entry = cache / key.substr(0, 2) / (key + ".skel");
  ASSERT_TRUE(fs::is_regular_file(entry)) << entry;
  std::string bytes = read_bytes(entry);
  bytes[bytes.size() / 2] ^= 0x01;  // in the payload, past the header line
  write_bytes(entry, bytes);

  ProcessResult result;
  const fs::path out = dir / "second";
  const json second = run_ok(run_args(config, out, cache, 2), dir / "logs", out, &result);
  ASSERT_FALSE(second.empty());
  EXPECT_NE(result.err.find(entry.string()), std::string::npos)
      << "stderr does not name the corrupt entry " << entry << ":\n"
      << result.err;
  EXPECT_EQ(second.at("extractions").get<int>(), 1);
  EXPECT_EQ(second.at("cache_hits").get<int>(), 2);
  EXPECT_TRUE(second.at("failed_models").empty());
  EXPECT_TRUE(same_outputs(dir / "first", out));

  // The recomputed skeleton replaced the bad entry.
  EXPECT_NE(read_bytes(entry), bytes);
  const json third = run_ok(run_args(config, dir / "third", cache, 2), dir / "logs", dir / "third");
  ASSERT_FALSE(third.empty());
  EXPECT_EQ(third.at("extractions").get<int>(), 0);
  EXPECT_EQ(third.at("cache_hits").get<int>(), 3);
}

}  // namespace
}  // namespace evbatch::e2e
