#include "evbatch/pipeline/results_db.h"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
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

// Writes a database of three pairs (one failed), in the order given by `order`.
void write_db(const fs::path& dir, const std::vector<int>& order) {
  fs::create_directories(dir);
  ResultsDb db = ResultsDb::create((dir / "results.sqlite.staged").string());
  const std::vector<eval::PairFile> files = {pair_file("a", "b", 0), pair_file("a", "c", 1)};
  for (const int k : order) {
    if (k < 2) {
      db.add_pair(k, files[k]);
    } else {
      db.add_failed_pair(k, "b", "c", "model c failed");
    }
  }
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
