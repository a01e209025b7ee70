#include "evbatch/pipeline/results_db.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "test_dir.h"

namespace evbatch::pipeline {
namespace {
namespace fs = std::filesystem;

eval::PairFile pair_file(const std::string& a, const std::string& b, int shift) {
  eval::PairFile f;
  f.fingerprint = "fp-" + a + b;
  f.a = {a, "cat", {{FeatureKind::kJunction, {}, {}, 0.1, 0.5, 0.0, "front_junction"},
                    {FeatureKind::kTerminal, {}, {}, 0.1, 0.9, 0.3, "nose"}}};
  f.b = {b, "dog", {{FeatureKind::kJunction, {}, {}, 0.1, 0.5, 0.0, "front_junction"},
                    {FeatureKind::kTerminal, {}, {}, 0.1, 0.9, -0.3, "nose"}}};
  f.scored = true;
  f.electors = 10 + shift;
  eval::PairMethodResult& voting = f.methods[eval::Method::kElectorsVoting];
  voting.pairs = {{0, 0, 10, 1.0, "front_junction", "front_junction", eval::Verdict::kCorrect},
                  {1, 1, 4 + shift, 0.5, "nose", "nose", eval::Verdict::kCorrect}};
  voting.counts = eval::MatchCounts{2, 2, 2, 2};
  f.methods[eval::Method::kAssignment].pairs = {
      {1, 0, 0, 0.0, "nose", "front_junction", eval::Verdict::kWrong}};
  f.methods[eval::Method::kAssignment].counts = eval::MatchCounts{0, 1, 1, 2};
  f.levels = {LevelStatistics{.level = 1, .candidates = 4, .rejected = {1, 0, 0, 0}, .tree_nodes = 3}};
  return f;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// One integer (or text) answer of `sql` on the database at `path`.
std::string query(const fs::path& path, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* s = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::string out;
  if (sqlite3_step(s) == SQLITE_ROW && sqlite3_column_text(s, 0) != nullptr) {
    out = reinterpret_cast<const char*>(sqlite3_column_text(s, 0));
  }
  sqlite3_finalize(s);
  sqlite3_close(db);
  return out;
}

const std::vector<eval::PairFile>& test_files() {
  static const std::vector<eval::PairFile> files = {pair_file("a", "b", 0), pair_file("a", "c", 1)};
  return files;
}

// Adds pairs of the test run (0 and 1 matched, 2 failed), in the order given by `order`.
void add_pairs(ResultsDb& db, const std::vector<int>& order) {
  for (const int k : order) {
    if (k < 2) {
      db.add_pair(k, test_files()[k]);
    } else {
      db.add_failed_pair(k, "b", "c", "model c failed");
    }
  }
}

// Adds what ends the test run (models, the collection stage's answer, the figures) and finishes
// the database into dir/results.sqlite.
void finish_run(ResultsDb& db, const fs::path& dir) {
  eval::ModelRecord ok;
  ok.id = "a";
  ok.model_class = "cat";
  ok.mesh = "a.off";
  ok.ok = true;
  ok.features = 2;
  eval::ModelRecord failed;
  failed.id = "c";
  failed.mesh = "c.off";
  failed.stage = "check";
  failed.reason = "no triangles";
  db.add_models({ok, failed});
  eval::CollectionEntry entry;
  entry.a = "a";
  entry.b = "b";
  entry.scored = true;
  entry.pairs = {{0, 0, 5, 1.0, "front_junction", "front_junction", eval::Verdict::kCorrect}};
  entry.counts = eval::MatchCounts{1, 1, 1, 2};
  db.add_collection_entry(entry);
  eval::Summary summary;
  summary.name = "test";
  summary.methods["electors_voting"].pooled = {{4, 4, 4, 4}, 2};
  summary.classes["cat|dog"]["electors_voting"] = {{4, 4, 4, 4}, 2};
  db.add_summary(summary);
  db.finish((dir / "results.sqlite").string());
}

// Writes a database of three pairs (one failed), in the order given by `order`.
void write_db(const fs::path& dir, const std::vector<int>& order) {
  fs::create_directories(dir);
  ResultsDb db = ResultsDb::create((dir / "results.sqlite.staged").string());
  add_pairs(db, order);
  finish_run(db, dir);
}

TEST(ResultsDb, HoldsThePairsMatchesLevelsModelsAndFigures) {
  const fs::path dir = testing::fresh_test_dir("evbatch-results-db");
  write_db(dir, {0, 1, 2});
  const fs::path db = dir / "results.sqlite";
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM pairs"), "3");
  EXPECT_EQ(query(db, "SELECT error FROM pairs WHERE ok = 0"), "model c failed");
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM match_details WHERE method = 'electors_voting'"), "4");
  EXPECT_EQ(query(db, "SELECT votes FROM match_details WHERE pair_id = 1"
                      " AND method = 'electors_voting' AND rank = 1"),
            "5");
  // The collection stage's answer joins its pair by the model ids; its count is the support.
  EXPECT_EQ(query(db, "SELECT support FROM match_details"
                      " WHERE a = 'a' AND b = 'b' AND method = 'collection_consistency'"),
            "5");
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM match_details WHERE verdict = 'wrong' AND label_a = 'nose'"),
            "2");
  EXPECT_EQ(query(db, "SELECT label_b FROM match_details WHERE a = 'a' AND b = 'c'"
                      " AND method = 'assignment'"),
            "front_junction");
  EXPECT_EQ(query(db, "SELECT correct FROM pair_count_details WHERE a = 'a' AND b = 'c'"
                      " AND method = 'assignment'"),
            "0");
  EXPECT_EQ(query(db, "SELECT COUNT(*) FROM features"), "6");  // a, b and c: two features each
  EXPECT_EQ(query(db, "SELECT rejected_t1 FROM levels WHERE pair_id = 0"), "1");
  EXPECT_EQ(query(db, "SELECT reason FROM models WHERE model_id = 'c'"), "no triangles");
  EXPECT_EQ(query(db, "SELECT precision FROM method_figures WHERE method = 'electors_voting'"), "1.0");
  EXPECT_EQ(query(db, "SELECT pairs FROM class_figures WHERE classes = 'cat|dog'"), "2");
  EXPECT_EQ(query(db, "SELECT value FROM run WHERE key = 'schema'"), std::to_string(kResultsDbSchema));
  // Only the final file remains.
  for (const std::string& f : ResultsDb::staging_files((dir / "results.sqlite.staged").string())) {
    EXPECT_FALSE(fs::exists(f)) << f;
  }
  EXPECT_FALSE(fs::exists(dir / "results.sqlite.vacuum"));
  fs::remove_all(dir);
}

TEST(ResultsDb, TheSameContentGivesTheSameBytesInAnyOrder) {
  const fs::path dir = testing::fresh_test_dir("evbatch-results-db-order");
  write_db(dir / "forward", {0, 1, 2});
  write_db(dir / "backward", {2, 1, 0});
  const std::string forward = read_bytes(dir / "forward" / "results.sqlite");
  EXPECT_FALSE(forward.empty());
  EXPECT_EQ(forward, read_bytes(dir / "backward" / "results.sqlite"));
  fs::remove_all(dir);
}

// What the database gives back of a pair is what its pair file gives.
// What a pair file says the tables read of it: counts per method, and for a scored pair
// electors voting's returned pairs' confidence and verdict.
eval::ScoredPair scored_pair_of(const eval::PairFile& file) {
  eval::ScoredPair out;
  out.a = file.a.id;
  out.b = file.b.id;
  out.class_a = file.a.model_class;
  out.class_b = file.b.model_class;
  for (const auto& [method, result] : file.methods) {
    if (result.counts) out.by_method[eval::name(method)] = *result.counts;
  }
  if (file.scored) {
    std::vector<eval::RatedVerdict>& rated = out.rated[eval::name(eval::Method::kElectorsVoting)];
    for (const eval::PairMatch& m : file.method(eval::Method::kElectorsVoting)->pairs) {
      rated.push_back({m.confidence, m.verdict});
    }
  }
  return out;
}

// The second model of the ok pair the database holds at `id` ("" when none).
std::string model_b_of(ResultsDb& db, int id) {
  std::string b;
  db.scan_pairs([&](ResultsDb::ScannedPair& p) {
    if (p.id == id) b = p.pair.b;
  });
  return b;
}

void expect_same_pair(const eval::ScoredPair& read, const eval::ScoredPair& expected) {
  EXPECT_EQ(read.a, expected.a);
  EXPECT_EQ(read.b, expected.b);
  EXPECT_EQ(read.class_a, expected.class_a);
  EXPECT_EQ(read.class_b, expected.class_b);
  ASSERT_EQ(read.by_method.size(), expected.by_method.size());
  for (const auto& [method, counts] : expected.by_method) {
    const eval::MatchCounts& c = read.by_method.at(method);
    EXPECT_EQ(std::vector<long>({c.correct, c.judged, c.returned, c.ground_truth}),
              std::vector<long>({counts.correct, counts.judged, counts.returned, counts.ground_truth}))
        << method;
  }
  ASSERT_EQ(read.rated.size(), expected.rated.size());
  for (const auto& [method, rated] : expected.rated) {
    const std::vector<eval::RatedVerdict>& r = read.rated.at(method);
    ASSERT_EQ(r.size(), rated.size());
    for (std::size_t i = 0; i < r.size(); ++i) {
      EXPECT_EQ(r[i].confidence, rated[i].confidence);
      EXPECT_EQ(r[i].verdict, rated[i].verdict);
    }
  }
}

// What the outputs read back from the database is what the pair files hold.
TEST(ResultsDb, TheScansReadBackThePairFilesResults) {
  const fs::path dir = testing::fresh_test_dir("evbatch-results-db-scans");
  ResultsDb db = ResultsDb::create((dir / "results.sqlite.staged").string());
  add_pairs(db, {2, 1, 0});
  std::vector<int> scanned;
  db.scan_pairs([&](ResultsDb::ScannedPair& p) {
    SCOPED_TRACE(p.id);
    ASSERT_LT(p.id, 2);  // the failed pair is not an ok pair
    scanned.push_back(p.id);
    const eval::PairFile& file = test_files()[p.id];
    EXPECT_EQ(p.scored, file.scored);
    EXPECT_EQ(p.electors, file.electors);
    EXPECT_EQ(p.truncated, file.truncated);
    expect_same_pair(p.pair, scored_pair_of(file));
  });
  EXPECT_EQ(scanned, (std::vector<int>{0, 1}));

  for (const bool only_c : {false, true}) {
    SCOPED_TRACE(only_c);
    const std::vector<std::string> models = {"c"};
    std::vector<int> answered;
    db.scan_answers(only_c ? &models : nullptr, [&](const AnsweredPair& r) {
      answered.push_back(r.sequence);
      const eval::PairFile& file = test_files()[r.sequence];
      EXPECT_EQ(r.a, file.a.id);
      EXPECT_EQ(r.b, file.b.id);
      EXPECT_EQ(r.scored, file.scored);
      const std::vector<eval::PairMatch>& voting = file.method(eval::Method::kElectorsVoting)->pairs;
      ASSERT_EQ(r.answer.pairs.size(), voting.size());
      for (std::size_t i = 0; i < r.answer.pairs.size(); ++i) {
        EXPECT_EQ(r.answer.pairs[i].p, voting[i].p);
        EXPECT_EQ(r.answer.pairs[i].q, voting[i].q);
        EXPECT_EQ(r.answer.pairs[i].votes, voting[i].votes);
      }
      EXPECT_EQ(r.answer.features_a, static_cast<int>(file.a.features.size()));
      EXPECT_EQ(r.answer.features_b, static_cast<int>(file.b.features.size()));
      EXPECT_EQ(r.answer.junctions_a, file.a.junction_count());
      EXPECT_EQ(r.answer.junctions_b, file.b.junction_count());
      EXPECT_EQ(*r.answer.labels_a, file.a.labels());
      EXPECT_EQ(*r.answer.labels_b, file.b.labels());
    });
    const std::vector<int> expected = only_c ? std::vector<int>{1} : std::vector<int>{0, 1};
    EXPECT_EQ(answered, expected);
  }

  std::vector<std::pair<std::string, long>> counts;
  db.scan_counts(eval::Method::kAssignment, [&](const std::string& a, const std::string& b, const eval::MatchCounts& c) {
    counts.emplace_back(a + "__" + b, c.judged);
  });
  const std::vector<std::pair<std::string, long>> expected_counts = {{"a__b", 1}, {"a__c", 1}};
  EXPECT_EQ(counts, expected_counts);

  const ResultsDb::PairFigures figures = db.pair_figures();
  EXPECT_EQ(figures.matched, 2);
  ASSERT_EQ(figures.failed_pairs.size(), 1u);
  EXPECT_EQ(figures.failed_pairs[0].a, "b");
  EXPECT_EQ(figures.failed_pairs[0].reason, "model c failed");
  EXPECT_EQ(figures.electors, test_files()[0].electors + test_files()[1].electors);
  EXPECT_EQ(figures.truncated, 0);
  EXPECT_EQ(figures.search_steps, (std::map<int, int>{{0, 2}}));
  LevelStatistics level_one = test_files()[0].levels[0];
  level_one += test_files()[1].levels[0];
  ASSERT_EQ(figures.levels.size(), 1u);
  EXPECT_EQ(figures.levels.at(1), level_one);
  db.finish((dir / "results.sqlite").string());
  fs::remove_all(dir);
}

// A reopened database keeps its pairs until each is kept (at its own id or another) or dropped;
// what the run then holds gives the bytes of a database written in one go, and what
// it did not take is gone.
TEST(ResultsDb, AReopenedDatabaseKeepsWhatIsKept) {
  const fs::path dir = testing::fresh_test_dir("evbatch-results-db-reopen");
  write_db(dir / "once", {0, 1, 2});
  // The same run again: a__c is reused, a__b and b__c matched again.
  fs::create_directories(dir / "again");
  fs::copy_file(dir / "once" / "results.sqlite", dir / "again" / "results.sqlite");
  {
    ResultsDb db = ResultsDb::reopen((dir / "again" / "results.sqlite.staged").string(),
                                     (dir / "again" / "results.sqlite").string());
    ASSERT_EQ(db.stored_pairs().size(), 3u);
    EXPECT_EQ(db.stored_pairs()[0].a + db.stored_pairs()[0].b, "ab");
    EXPECT_EQ(db.stored_pairs()[0].fingerprint, test_files()[0].fingerprint);
    EXPECT_FALSE(db.stored_pairs()[2].ok);
    EXPECT_EQ(db.stored_pairs()[2].error, "model c failed");
    db.keep_pair(1, 1);
    EXPECT_EQ(model_b_of(db, 1), "c");
    EXPECT_THROW(db.keep_pair(1, 1), std::logic_error);  // decided already
    db.drop_pair(0);
    db.add_pair(0, test_files()[0]);
    db.drop_pair(2);
    db.add_failed_pair(2, "b", "c", "model c failed");
    finish_run(db, dir / "again");
  }
  EXPECT_EQ(read_bytes(dir / "once" / "results.sqlite"), read_bytes(dir / "again" / "results.sqlite"));

  // Pair ids that move (a model added before them): each stored pair is kept at another id, one
  // in the place of another that is still undecided.
  {
    ResultsDb db = ResultsDb::reopen((dir / "again" / "results.sqlite.staged").string(),
                                     (dir / "again" / "results.sqlite").string());
    db.keep_pair(0, 1);  // a__b into a__c's place
    db.keep_pair(1, 5);  // a__c, moved aside a moment ago
    db.drop_pair(2);
    EXPECT_EQ(model_b_of(db, 1), "b");
    EXPECT_EQ(model_b_of(db, 5), "c");
    db.finish((dir / "again" / "results.sqlite").string());
  }
  EXPECT_EQ(query(dir / "again" / "results.sqlite", "SELECT group_concat(pair_id) FROM pairs"), "1,5");
  EXPECT_EQ(query(dir / "again" / "results.sqlite",
                  "SELECT COUNT(*) FROM matches WHERE pair_id NOT IN (1, 5)"),
            "0");

  // A pair the run no longer has (a__c, of a model left out) stays undecided: once the pair stage
  // is over, drop_undecided() removes it, so the scans that make the outputs do not see it.
  {
    ResultsDb db = ResultsDb::reopen((dir / "again" / "results.sqlite.staged").string(),
                                     (dir / "again" / "results.sqlite").string());
    ASSERT_EQ(db.stored_pairs().size(), 2u);
    db.keep_pair(0, 1);
    std::vector<int> before, after;
    db.scan_pairs([&](ResultsDb::ScannedPair& p) { before.push_back(p.id); });
    db.drop_undecided();
    db.scan_pairs([&](ResultsDb::ScannedPair& p) { after.push_back(p.id); });
    EXPECT_EQ(before, (std::vector<int>{1, 5}));
    EXPECT_EQ(after, std::vector<int>{1});
    EXPECT_EQ(db.pair_figures().matched, 1);
    int answers = 0;
    db.scan_answers(nullptr, [&](const AnsweredPair&) { ++answers; });
    EXPECT_EQ(answers, 1);
    db.finish((dir / "again" / "results.sqlite").string());
  }
  EXPECT_EQ(query(dir / "again" / "results.sqlite", "SELECT group_concat(pair_id) FROM pairs"), "1");

  // Reopened with nothing kept: the finished database holds no pair and no feature.
  {
    ResultsDb none = ResultsDb::reopen((dir / "again" / "results.sqlite.staged").string(),
                                       (dir / "again" / "results.sqlite").string());
    none.finish((dir / "again" / "results.sqlite").string());
  }
  EXPECT_EQ(query(dir / "again" / "results.sqlite", "SELECT COUNT(*) FROM pairs"), "0");
  EXPECT_EQ(query(dir / "again" / "results.sqlite", "SELECT COUNT(*) FROM features"), "0");
  EXPECT_EQ(query(dir / "again" / "results.sqlite", "SELECT COUNT(*) FROM models"), "0");
  fs::remove_all(dir);
}

TEST(ResultsDb, ReopeningWhatIsNotAResultsDatabaseIsANamedError) {
  const fs::path dir = testing::fresh_test_dir("evbatch-results-db-garbage");
  const fs::path staged = dir / "results.sqlite.staged";
  fs::create_directories(dir);
  std::ofstream(staged) << "not a database, only some text that is long enough to be read";
  ASSERT_TRUE(fs::is_regular_file(staged));
  try {
    (void)ResultsDb::reopen(staged.string(), (dir / "results.sqlite").string());
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(staged.string()), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Shard databases copied into one give the bytes of the database written in one go; a shard
// copied twice, or a file that is no results database, is an error naming it.
TEST(ResultsDb, ShardDatabasesAddUpToTheRunsDatabase) {
  const fs::path dir = testing::fresh_test_dir("evbatch-results-db-shards");
  write_db(dir / "once", {0, 1, 2});
  const std::vector<std::vector<int>> shards = {{1}, {0, 2}};
  for (std::size_t k = 0; k < shards.size(); ++k) {
    const fs::path shard = dir / ("shard" + std::to_string(k));
    fs::create_directories(shard);
    ResultsDb db = ResultsDb::create((shard / "results.sqlite.staged").string());
    add_pairs(db, shards[k]);
    db.finish((shard / "results.sqlite").string());
  }
  fs::create_directories(dir / "merged");
  ResultsDb merged = ResultsDb::create((dir / "merged" / "results.sqlite.staged").string());
  const std::vector<ResultsDb::StoredPair> first = merged.add_database((dir / "shard0" / "results.sqlite").string());
  ASSERT_EQ(first.size(), 1u);
  EXPECT_EQ(first[0].id, 1);
  const std::vector<ResultsDb::StoredPair> second = merged.add_database((dir / "shard1" / "results.sqlite").string());
  ASSERT_EQ(second.size(), 2u);
  EXPECT_EQ(second[0].id, 0);
  EXPECT_EQ(second[1].id, 2);
  EXPECT_FALSE(second[1].ok);
  for (const fs::path& bad : {dir / "shard0" / "results.sqlite", dir / "shard0" / "absent.sqlite",
                              dir / "once" / "results.sqlite.vacuum"}) {
    if (bad.filename() == "results.sqlite.vacuum") std::ofstream(bad) << std::string(5000, 'x');
    try {
      (void)merged.add_database(bad.string());
      ADD_FAILURE() << "expected an error for " << bad;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(bad.string()), std::string::npos) << e.what();
    }
  }
  finish_run(merged, dir / "merged");
  EXPECT_EQ(read_bytes(dir / "once" / "results.sqlite"), read_bytes(dir / "merged" / "results.sqlite"));
  fs::remove_all(dir);
}

TEST(ResultsDb, AnUnwritableFolderIsANamedError) {
  try {
    (void)ResultsDb::create("/proc/evbatch-no-such-dir/results.sqlite.staged");
    FAIL() << "expected an error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/proc/evbatch-no-such-dir/results.sqlite.staged"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace evbatch::pipeline
