#include "evbatch/pipeline/results_db.h"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <unordered_map>

#include "evbatch/pipeline/content_hash.h"
#include "evbatch/pipeline/file_util.h"

namespace evbatch::pipeline {
namespace fs = std::filesystem;

namespace {

// A transaction ends after this many pairs or this long, whichever comes first: it bounds what
// waits uncommitted in the WAL, and what a killed run loses of its database (a resumed run
// continues from what was committed).
constexpr int kPairsPerTransaction = 256;
constexpr auto kTransactionSpan = std::chrono::milliseconds(500);
// flush() commits unless the last commit is more recent than this: while the pairs stream faster
// than they are written, commits stay this far apart.
constexpr auto kFlushInterval = std::chrono::milliseconds(50);

// How long the writer waits for a lock another connection holds (a reader of the staging file).
constexpr int kBusyTimeoutMilliseconds = 10000;

// The tables that hold one pair's rows, keyed by pair_id.
constexpr std::array<const char*, 4> kPairTables = {"pairs", "matches", "pair_counts", "levels"};

// The levels table's figure columns, in LevelStatistics' order after `level`.
std::vector<std::string> level_column_names() {
  std::vector<std::string> names = {"candidates"};
  for (int t = 0; t < kPruningTestCount; ++t) {
    names.push_back(std::string("rejected_") + pruning_test_name(static_cast<PruningTest>(t)));
  }
  for (const char* name : {"t4_degenerate", "tree_nodes", "pairs_in_sets", "correct_pairs"}) names.push_back(name);
  return names;
}

std::string level_columns() {
  std::string columns;
  for (const std::string& name : level_column_names()) {
    columns += (columns.empty() ? "" : ", ") + name + " INTEGER NOT NULL";
  }
  return columns;
}

// The schema; every table has a primary key that the run's content fixes (no rowid order), so
// the database's content, and its VACUUM copy, do not depend on the order rows arrive in. Methods,
// verdicts and feature labels are stored once and referenced by number (matches are most of the
// file); the views give them by name.
std::string schema() {
  return "CREATE TABLE run (key TEXT PRIMARY KEY, value TEXT NOT NULL) WITHOUT ROWID;"
         "CREATE TABLE methods (method_id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE,"
         " title TEXT NOT NULL);"
         "CREATE TABLE verdicts (verdict_id INTEGER PRIMARY KEY, name TEXT NOT NULL UNIQUE);"
         "CREATE TABLE models (model_id TEXT PRIMARY KEY, class TEXT NOT NULL, mesh TEXT NOT NULL,"
         " ok INTEGER NOT NULL, stage TEXT, reason TEXT, features INTEGER, junctions INTEGER,"
         " landmarks INTEGER, labelled_features INTEGER, coverage REAL, skeleton_cache_key TEXT)"
         " WITHOUT ROWID;"
         "CREATE TABLE features (model_id TEXT NOT NULL, feature INTEGER NOT NULL,"
         " kind TEXT NOT NULL, label TEXT NOT NULL, PRIMARY KEY (model_id, feature)) WITHOUT ROWID;"
         "CREATE TABLE pairs (pair_id INTEGER PRIMARY KEY, a TEXT NOT NULL, b TEXT NOT NULL,"
         " ok INTEGER NOT NULL, error TEXT, class_a TEXT, class_b TEXT, scored INTEGER,"
         " features_a INTEGER, features_b INTEGER, electors INTEGER, mirror_electors INTEGER,"
         " tree_nodes INTEGER, truncated INTEGER, truncation_reason TEXT, search_step INTEGER,"
         " epsilon_c REAL, epsilon_rd REAL, elector_min_level INTEGER, fingerprint TEXT);"
         "CREATE UNIQUE INDEX pairs_by_models ON pairs (a, b);"
         "CREATE TABLE matches (pair_id INTEGER NOT NULL, method_id INTEGER NOT NULL,"
         " rank INTEGER NOT NULL, p INTEGER NOT NULL, q INTEGER NOT NULL, votes INTEGER,"
         " support INTEGER, confidence REAL NOT NULL, verdict_id INTEGER NOT NULL,"
         " PRIMARY KEY (pair_id, method_id, rank)) WITHOUT ROWID;"
         "CREATE TABLE pair_counts (pair_id INTEGER NOT NULL, method_id INTEGER NOT NULL,"
         " correct INTEGER NOT NULL, judged INTEGER NOT NULL, returned INTEGER NOT NULL,"
         " ground_truth INTEGER NOT NULL, PRIMARY KEY (pair_id, method_id)) WITHOUT ROWID;"
         "CREATE TABLE levels (pair_id INTEGER NOT NULL, level INTEGER NOT NULL, " +
         level_columns() +
         ", PRIMARY KEY (pair_id, level)) WITHOUT ROWID;"
         "CREATE TABLE method_figures (method TEXT PRIMARY KEY, pairs INTEGER NOT NULL,"
         " correct INTEGER NOT NULL, judged INTEGER NOT NULL, returned INTEGER NOT NULL,"
         " ground_truth INTEGER NOT NULL, precision REAL, recall REAL, strict_precision REAL,"
         " empty_pairs INTEGER NOT NULL) WITHOUT ROWID;"
         "CREATE TABLE class_figures (classes TEXT NOT NULL, method TEXT NOT NULL,"
         " pairs INTEGER NOT NULL, correct INTEGER NOT NULL, judged INTEGER NOT NULL,"
         " returned INTEGER NOT NULL, ground_truth INTEGER NOT NULL, precision REAL, recall REAL,"
         " strict_precision REAL, PRIMARY KEY (classes, method)) WITHOUT ROWID;"
         "CREATE VIEW match_details AS SELECT m.pair_id, p.a, p.b, p.class_a, p.class_b,"
         " me.name AS method, m.rank, m.p, m.q, fa.kind AS kind, fa.label AS label_a,"
         " fb.label AS label_b, m.votes, m.support, m.confidence, v.name AS verdict"
         " FROM matches m JOIN pairs p USING (pair_id) JOIN methods me USING (method_id)"
         " JOIN verdicts v USING (verdict_id)"
         " JOIN features fa ON fa.model_id = p.a AND fa.feature = m.p"
         " JOIN features fb ON fb.model_id = p.b AND fb.feature = m.q;"
         "CREATE VIEW pair_count_details AS SELECT c.pair_id, p.a, p.b, p.class_a, p.class_b,"
         " me.name AS method, c.correct, c.judged, c.returned, c.ground_truth"
         " FROM pair_counts c JOIN pairs p USING (pair_id) JOIN methods me USING (method_id);";
}

int verdict_id(eval::Verdict v) { return static_cast<int>(v); }
int method_id(eval::Method m) { return static_cast<int>(m); }

// Column `column` of the statement's current row as text ("" for NULL).
std::string column_text(sqlite3_stmt* s, int column) {
  const unsigned char* v = sqlite3_column_text(s, column);
  return v != nullptr ? std::string(reinterpret_cast<const char*>(v)) : std::string();
}

}  // namespace

struct ResultsDb::State {
  std::string path;
  sqlite3* db = nullptr;
  std::map<std::string, sqlite3_stmt*> statements;  // by SQL text
  int pairs_in_transaction = 0;
  bool in_transaction = false;
  std::chrono::steady_clock::time_point transaction_start;
  std::chrono::steady_clock::time_point last_commit = std::chrono::steady_clock::now();
  std::set<std::string> models_with_features;  // whose features rows are written
  // reopen(): the pairs the database held, each at its id there until it is kept or dropped.
  std::vector<StoredPair> stored;
  std::vector<long long> stored_at;           // by position in `stored`: its rows' pair_id now
  std::unordered_map<long long, int> pending;  // pair_id -> position, of the undecided ones
  long long next_aside = -1;                  // vacate(): where the next one goes (below all)
  // Per model: its feature labels ("" = unlabelled) and junction count, as the scans read them.
  struct ModelFeatures {
    std::shared_ptr<const std::vector<std::string>> labels;
    int junctions = 0;
  };
  std::map<std::string, ModelFeatures> features_read;

  // A model's features as the database holds them (read once).
  const ModelFeatures& features_of(const std::string& id) {
    auto it = features_read.find(id);
    if (it != features_read.end()) return it->second;
    sqlite3_stmt* s = statement("SELECT kind, label FROM features WHERE model_id = ? ORDER BY feature");
    sqlite3_bind_text(s, 1, id.c_str(), static_cast<int>(id.size()), SQLITE_TRANSIENT);
    std::vector<std::string> labels;
    ModelFeatures features;
    while (sqlite3_step(s) == SQLITE_ROW) {
      features.junctions += column_text(s, 0) == feature_kind_name(FeatureKind::kJunction) ? 1 : 0;
      labels.push_back(column_text(s, 1));
    }
    sqlite3_reset(s);
    features.labels = std::make_shared<const std::vector<std::string>>(std::move(labels));
    return features_read.emplace(id, std::move(features)).first->second;
  }
  // The feature counts and labels of an answer of models a and b.
  void set_models(PairAnswer& answer, const std::string& a, const std::string& b) {
    const ModelFeatures& fa = features_of(a);
    const ModelFeatures& fb = features_of(b);
    answer.labels_a = fa.labels;
    answer.labels_b = fb.labels;
    answer.features_a = static_cast<int>(fa.labels->size());
    answer.features_b = static_cast<int>(fb.labels->size());
    answer.junctions_a = fa.junctions;
    answer.junctions_b = fb.junctions;
  }

  ~State() {
    for (auto& [sql, statement] : statements) sqlite3_finalize(statement);
    if (db != nullptr) sqlite3_close(db);
  }

  [[noreturn]] void fail(int code, const std::string& what) const {
    const std::string message = path + ": " + what + ": " +
                                (db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(code));
    if (code == SQLITE_FULL) throw DiskFullError(path, message);
    throw std::runtime_error(message);
  }

  void exec(const std::string& sql) {
    char* error = nullptr;
    const int code = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &error);
    if (code != SQLITE_OK) {
      const std::string text = error != nullptr ? error : sqlite3_errstr(code);
      sqlite3_free(error);
      if (code == SQLITE_FULL) throw DiskFullError(path, text);
      throw std::runtime_error(path + ": " + text);
    }
  }

  sqlite3_stmt* statement(const std::string& sql) {
    auto it = statements.find(sql);
    if (it != statements.end()) {
      sqlite3_reset(it->second);
      sqlite3_clear_bindings(it->second);
      return it->second;
    }
    sqlite3_stmt* s = nullptr;
    const int code = sqlite3_prepare_v2(db, sql.c_str(), -1, &s, nullptr);
    if (code != SQLITE_OK) fail(code, "cannot prepare '" + sql + "'");
    statements.emplace(sql, s);
    return s;
  }

  void begin() {
    if (!in_transaction) {
      exec("BEGIN");
      in_transaction = true;
      transaction_start = std::chrono::steady_clock::now();
    }
  }
  // Moves one pair's rows from pair_id `from` to `to` (which is free).
  void move_pair(long long from, long long to);
  // Makes `index` free for a pair of the run: an undecided stored pair there moves aside.
  void vacate(long long index) {
    if (pending.empty()) return;
    const auto it = pending.find(index);
    if (it == pending.end()) return;
    const int position = it->second;
    pending.erase(it);
    const long long aside = next_aside--;
    move_pair(index, aside);
    stored_at[position] = aside;
    pending.emplace(aside, position);
  }
  // After a pair: ends the transaction when it is full or old enough.
  void pair_added() {
    if (++pairs_in_transaction >= kPairsPerTransaction ||
        std::chrono::steady_clock::now() - transaction_start >= kTransactionSpan) {
      commit();
    }
  }
  void commit() {
    if (in_transaction) {
      exec("COMMIT");
      in_transaction = false;
      pairs_in_transaction = 0;
      last_commit = std::chrono::steady_clock::now();
    }
  }
};

namespace {

// Binds the values of one row and steps the statement.
class Row {
 public:
  Row(ResultsDb::State& state, sqlite3_stmt* statement) : state_(state), s_(statement) {}
  Row& integer(long long v) {
    sqlite3_bind_int64(s_, ++at_, v);
    return *this;
  }
  Row& real(double v) {
    sqlite3_bind_double(s_, ++at_, v);
    return *this;
  }
  Row& real(const std::optional<double>& v) {
    if (v) return real(*v);
    return null();
  }
  Row& text(const std::string& v) {
    sqlite3_bind_text(s_, ++at_, v.c_str(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
    return *this;
  }
  Row& null() {
    sqlite3_bind_null(s_, ++at_);
    return *this;
  }
  // The four counts, then precision, recall and strict precision (NULL when undefined).
  Row& counts_and_ratios(const eval::MatchCounts& c) {
    integer(c.correct).integer(c.judged).integer(c.returned).integer(c.ground_truth);
    return real(c.precision()).real(c.recall()).real(c.strict_precision());
  }
  void insert() {
    const int code = sqlite3_step(s_);
    if (code != SQLITE_DONE) state_.fail(code, "insert failed");
  }

 private:
  ResultsDb::State& state_;
  sqlite3_stmt* s_;
  int at_ = 0;
};

// A LevelStatistics from the statement's columns from `first` on: level, then the figure columns.
LevelStatistics read_level(sqlite3_stmt* s, int first) {
  LevelStatistics l;
  int column = first;
  l.level = sqlite3_column_int(s, column++);
  l.candidates = sqlite3_column_int64(s, column++);
  for (std::int64_t& r : l.rejected) r = sqlite3_column_int64(s, column++);
  l.t4_degenerate = sqlite3_column_int64(s, column++);
  l.tree_nodes = sqlite3_column_int64(s, column++);
  l.pairs_in_sets = sqlite3_column_int64(s, column++);
  l.correct_pairs = sqlite3_column_int64(s, column++);
  return l;
}

std::string placeholders(int n) {
  std::string out = "(";
  for (int i = 0; i < n; ++i) out += i == 0 ? "?" : ", ?";
  return out + ")";
}

void insert_counts(ResultsDb::State& st, int pair_id, eval::Method method,
                   const eval::MatchCounts& c) {
  Row(st, st.statement("INSERT INTO pair_counts VALUES " + placeholders(6)))
      .integer(pair_id)
      .integer(method_id(method))
      .integer(c.correct)
      .integer(c.judged)
      .integer(c.returned)
      .integer(c.ground_truth)
      .insert();
}

// A method's returned pairs in rank order: PairMatch with its votes, CollectionMatch with its
// support (the other column stays NULL).
template <class Match>
void insert_matches(ResultsDb::State& st, int pair_id, eval::Method method,
                    const std::vector<Match>& pairs, std::int64_t Match::*count) {
  const bool votes = std::is_same_v<Match, eval::PairMatch>;
  for (std::size_t rank = 0; rank < pairs.size(); ++rank) {
    const Match& m = pairs[rank];
    Row row(st, st.statement("INSERT INTO matches VALUES " + placeholders(9)));
    row.integer(pair_id).integer(method_id(method)).integer(static_cast<long long>(rank));
    row.integer(m.p).integer(m.q);
    if (votes) {
      row.integer(m.*count).null();
    } else {
      row.null().integer(m.*count);
    }
    row.real(m.confidence).integer(verdict_id(m.verdict)).insert();
  }
}

// A pair side's features, once per model (replacing what a reopened database held of it).
void insert_features(ResultsDb::State& st, const eval::PairSide& side) {
  if (!st.models_with_features.insert(side.id).second) return;
  st.features_read.erase(side.id);
  Row(st, st.statement("DELETE FROM features WHERE model_id = ?")).text(side.id).insert();
  for (std::size_t f = 0; f < side.features.size(); ++f) {
    Row(st, st.statement("INSERT INTO features VALUES " + placeholders(4)))
        .text(side.id)
        .integer(static_cast<long long>(f))
        .text(feature_kind_name(side.features[f].kind))
        .text(side.features[f].label)
        .insert();
  }
}

// VACUUM INTO carries counters of the source's history into the header: the file change counter
// (offset 24) and the schema cookie (40), which count transactions and schema changes (a resumed
// run's staging file has had more of both). They are set to 1, with the "version-valid-for"
// number (92), which must equal the change counter for the header's page count to hold: the
// header then depends on the content only. The file is closed; the next connection reads them.
void canonical_header(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  const unsigned char one[4] = {0, 0, 0, 1};
  bool ok = true;
  for (const off_t offset : {24, 40, 92}) ok = ok && ::pwrite(fd, one, 4, offset) == 4;
  const int error = errno;
  ::close(fd);
  if (!ok) {
    if (is_disk_full_errno(error)) throw DiskFullError(path, std::strerror(error));
    throw std::runtime_error(path + ": cannot write its header: " + std::strerror(error));
  }
}

void fsync_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open: " + std::strerror(errno));
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (result != 0) {
    if (is_disk_full_errno(error)) throw DiskFullError(path, std::strerror(error));
    throw std::runtime_error(path + ": fsync failed: " + std::strerror(error));
  }
}

// One text value of `sql` (its first row and column), or nullopt without a row or for NULL.
std::optional<std::string> single_text(ResultsDb::State& st, const std::string& sql) {
  sqlite3_stmt* s = nullptr;
  const int code = sqlite3_prepare_v2(st.db, sql.c_str(), -1, &s, nullptr);
  if (code != SQLITE_OK) st.fail(code, "cannot read the database");
  std::optional<std::string> out;
  const int step = sqlite3_step(s);
  if (step == SQLITE_ROW && sqlite3_column_type(s, 0) != SQLITE_NULL) out = column_text(s, 0);
  sqlite3_finalize(s);
  if (step != SQLITE_ROW && step != SQLITE_DONE) st.fail(step, "cannot read the database");
  return out;
}

// Checks that schema `name` ("main", or an attached one) of the open database is an intact
// results database of this schema version, with this build's methods and verdicts; the error
// names `file`.
void check_results_db(ResultsDb::State& st, const std::string& name, const std::string& file) {
  std::optional<std::string> integrity;
  try {
    integrity = single_text(st, "PRAGMA " + name + ".quick_check");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(file + ": not a readable results database (" + e.what() + ")");
  }
  if (integrity != "ok") {
    throw std::runtime_error(file + ": damaged database (" + integrity.value_or("no answer") + ")");
  }
  std::optional<std::string> version;
  try {
    version = single_text(st, "SELECT value FROM " + name + ".run WHERE key = 'schema'");
  } catch (const std::runtime_error&) {
  }
  if (version != std::to_string(kResultsDbSchema)) {
    throw std::runtime_error(file + ": not a results database of schema " +
                             std::to_string(kResultsDbSchema) +
                             (version ? " (schema " + *version + ")" : ""));
  }
  std::string methods;
  for (const eval::Method m : eval::kAllMethods) {
    methods += std::to_string(method_id(m)) + "=" + eval::name(m) + ";";
  }
  const std::optional<std::string> stored = single_text(
      st, "SELECT group_concat(method_id || '=' || name || ';', '') FROM (SELECT * FROM " + name +
              ".methods ORDER BY method_id)");
  if (stored != methods) {
    throw std::runtime_error(file + ": its methods table is not this build's (" +
                             stored.value_or("empty") + ")");
  }
}

// The pairs of schema `name`, by pair_id in `order` ("ASC" or "DESC").
std::vector<ResultsDb::StoredPair> read_pairs(ResultsDb::State& st, const std::string& name,
                                              const std::string& order) {
  const std::string sql = "SELECT pair_id, a, b, ok, fingerprint, error FROM " + name +
                          ".pairs ORDER BY pair_id " + order;
  sqlite3_stmt* s = nullptr;
  int step = sqlite3_prepare_v2(st.db, sql.c_str(), -1, &s, nullptr);
  std::vector<ResultsDb::StoredPair> pairs;
  while (step == SQLITE_OK || step == SQLITE_ROW) {
    if ((step = sqlite3_step(s)) != SQLITE_ROW) break;
    pairs.push_back({sqlite3_column_int(s, 0), column_text(s, 1), column_text(s, 2),
                     sqlite3_column_int(s, 3) != 0, column_text(s, 4), column_text(s, 5)});
  }
  sqlite3_finalize(s);
  if (step != SQLITE_DONE) st.fail(step, "cannot read the pairs");
  return pairs;
}

// Runs `sql` with one integer parameter per '?', in order.
void exec_with(ResultsDb::State& st, const std::string& sql, const std::vector<long long>& values) {
  sqlite3_stmt* s = st.statement(sql);
  for (std::size_t k = 0; k < values.size(); ++k) sqlite3_bind_int64(s, static_cast<int>(k) + 1, values[k]);
  const int code = sqlite3_step(s);
  if (code != SQLITE_DONE) st.fail(code, "'" + sql + "' failed");
}

void delete_pair_rows(ResultsDb::State& st, long long id) {
  for (const char* table : kPairTables) {
    exec_with(st, std::string("DELETE FROM ") + table + " WHERE pair_id = ?", {id});
  }
}

}  // namespace

void ResultsDb::State::move_pair(long long from, long long to) {
  for (const char* table : kPairTables) {
    exec_with(*this, std::string("UPDATE ") + table + " SET pair_id = ? WHERE pair_id = ?", {to, from});
  }
}

ResultsDb::ResultsDb(std::unique_ptr<State> state) : state_(std::move(state)) {}
ResultsDb::ResultsDb(ResultsDb&&) noexcept = default;
ResultsDb& ResultsDb::operator=(ResultsDb&&) noexcept = default;
ResultsDb::~ResultsDb() = default;

std::vector<std::string> ResultsDb::staging_files(const std::string& staging_path) {
  return {staging_path, staging_path + "-wal", staging_path + "-shm", staging_path + "-journal"};
}

ResultsDb ResultsDb::create(const std::string& staging_path) {
  std::error_code error;
  for (const std::string& f : staging_files(staging_path)) fs::remove(f, error);
  fs::create_directories(fs::path(staging_path).parent_path(), error);
  auto state = std::make_unique<State>();
  state->path = staging_path;
  const int code = sqlite3_open_v2(staging_path.c_str(), &state->db,
                                   SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr);
  if (code != SQLITE_OK) state->fail(code, "cannot create the results database");
  // A reader (a user's sqlite3, a monitoring query) may hold a lock for a moment: wait for it.
  sqlite3_busy_timeout(state->db, kBusyTimeoutMilliseconds);
  state->exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  state->exec(schema());
  Row(*state, state->statement("INSERT INTO run VALUES (?, ?)"))
      .text("schema")
      .text(std::to_string(kResultsDbSchema))
      .insert();
  for (const eval::Method m : eval::kAllMethods) {
    Row(*state, state->statement("INSERT INTO methods VALUES (?, ?, ?)"))
        .integer(method_id(m))
        .text(eval::name(m))
        .text(eval::title(m))
        .insert();
  }
  for (const eval::Verdict v : {eval::Verdict::kCorrect, eval::Verdict::kWrong, eval::Verdict::kNotJudged}) {
    Row(*state, state->statement("INSERT INTO verdicts VALUES (?, ?)"))
        .integer(verdict_id(v))
        .text(eval::verdict_name(v))
        .insert();
  }
  return ResultsDb(std::move(state));
}

namespace {
// Opens the results database at `path` with `flags` and checks it (errors name `source`).
std::unique_ptr<ResultsDb::State> open_existing(const std::string& path, int flags, const std::string& source) {
  auto state = std::make_unique<ResultsDb::State>();
  state->path = path;
  const int code = sqlite3_open_v2(path.c_str(), &state->db, flags, nullptr);
  if (code != SQLITE_OK) state->fail(code, "cannot open the results database");
  sqlite3_busy_timeout(state->db, kBusyTimeoutMilliseconds);
  check_results_db(*state, "main", source);
  return state;
}
}  // namespace

ResultsDb ResultsDb::reopen(const std::string& staging_path, const std::string& previous_final) {
  std::error_code error;
  // The file the checks name: the staging file, or the finished database it is a copy of.
  std::string source = staging_path;
  if (!fs::exists(staging_path, error)) {
    if (!fs::is_regular_file(previous_final, error)) return create(staging_path);
    source = previous_final;
    for (const std::string& f : staging_files(staging_path)) fs::remove(f, error);
    fs::copy_file(previous_final, staging_path, error);
    if (error) {
      if (is_disk_full_errno(error.value())) throw DiskFullError(staging_path, error.message());
      throw std::runtime_error(previous_final + ": cannot copy to " + staging_path + ": " + error.message());
    }
  }
  std::unique_ptr<State> state = open_existing(staging_path, SQLITE_OPEN_READWRITE, source);
  State& st = *state;
  st.exec("PRAGMA journal_mode=WAL; PRAGMA synchronous=NORMAL;");
  // What described the whole run is written again at its end.
  const int collection = method_id(eval::Method::kCollectionConsistency);
  st.exec("BEGIN;"
          "DELETE FROM run WHERE key <> 'schema'; DELETE FROM models;"
          "DELETE FROM method_figures; DELETE FROM class_figures;"
          "DELETE FROM matches WHERE method_id = " + std::to_string(collection) + ";"
          "DELETE FROM pair_counts WHERE method_id = " + std::to_string(collection) + ";"
          "COMMIT;");
  // The pairs stay where they are: a run of the same models takes each at its own id.
  st.stored = read_pairs(st, "main", "ASC");
  for (int k = 0; k < static_cast<int>(st.stored.size()); ++k) {
    st.stored_at.push_back(st.stored[k].id);
    st.pending.emplace(st.stored[k].id, k);
    st.next_aside = std::min(st.next_aside, static_cast<long long>(st.stored[k].id) - 1);
  }
  return ResultsDb(std::move(state));
}

const std::vector<ResultsDb::StoredPair>& ResultsDb::stored_pairs() const { return state_->stored; }

namespace {
// The current pair_id of undecided stored pair `position`; throws for a decided or unknown one.
long long pending_id(ResultsDb::State& st, int position, const char* what) {
  if (position < 0 || position >= static_cast<int>(st.stored_at.size()) ||
      st.pending.count(st.stored_at[position]) == 0) {
    throw std::logic_error(std::string(what) + ": " + std::to_string(position) +
                           " is not an undecided stored pair");
  }
  return st.stored_at[position];
}
}  // namespace

void ResultsDb::keep_pair(int stored, int index) {
  State& st = *state_;
  const long long at = pending_id(st, stored, "keep_pair");
  st.begin();
  st.pending.erase(at);
  if (at != index) {
    st.vacate(index);
    st.move_pair(at, index);
  }
  st.stored_at[stored] = index;
  st.pair_added();
}

void ResultsDb::drop_pair(int stored) {
  State& st = *state_;
  const long long at = pending_id(st, stored, "drop_pair");
  st.begin();
  st.pending.erase(at);
  delete_pair_rows(st, at);
}

std::vector<ResultsDb::StoredPair> ResultsDb::add_database(const std::string& path, bool collection_answers) {
  State& st = *state_;
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw std::runtime_error(path + ": missing");
  st.commit();  // ATTACH needs no open transaction
  {
    sqlite3_stmt* attach = nullptr;
    int code = sqlite3_prepare_v2(st.db, "ATTACH ? AS source", -1, &attach, nullptr);
    if (code == SQLITE_OK) {
      sqlite3_bind_text(attach, 1, path.c_str(), static_cast<int>(path.size()), SQLITE_TRANSIENT);
      code = sqlite3_step(attach);
    }
    sqlite3_finalize(attach);
    if (code != SQLITE_DONE && code != SQLITE_OK) {
      throw std::runtime_error(path + ": cannot open: " + sqlite3_errmsg(st.db));
    }
  }
  std::vector<StoredPair> pairs;
  try {
    check_results_db(st, "source", path);
    const std::optional<std::string> shared =
        single_text(st, "SELECT pair_id FROM source.pairs WHERE pair_id IN (SELECT pair_id FROM main.pairs) LIMIT 1");
    if (shared) throw std::runtime_error(path + ": pair " + *shared + " is in an earlier database too");
    try {
      pairs = read_pairs(st, "source", "ASC");
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(path + ": " + e.what());
    }
    // -1: no method is left out.
    const int left_out = collection_answers ? -1 : method_id(eval::Method::kCollectionConsistency);
    st.exec("BEGIN;"
            "INSERT INTO main.pairs SELECT * FROM source.pairs;"
            "INSERT INTO main.matches SELECT * FROM source.matches WHERE method_id <> " + std::to_string(left_out) + ";"
            "INSERT INTO main.pair_counts SELECT * FROM source.pair_counts WHERE method_id <> " + std::to_string(left_out) + ";"
            "INSERT INTO main.levels SELECT * FROM source.levels;"
            "INSERT OR IGNORE INTO main.features SELECT * FROM source.features;"
            "COMMIT;");
  } catch (...) {
    sqlite3_exec(st.db, "ROLLBACK", nullptr, nullptr, nullptr);
    sqlite3_exec(st.db, "DETACH source", nullptr, nullptr, nullptr);
    throw;
  }
  st.exec("DETACH source");
  return pairs;
}

void ResultsDb::drop_collection_answers() {
  State& st = *state_;
  st.begin();
  const std::string collection = std::to_string(method_id(eval::Method::kCollectionConsistency));
  st.exec("DELETE FROM matches WHERE method_id = " + collection + ";"
          "DELETE FROM pair_counts WHERE method_id = " + collection + ";");
}

namespace {
std::string hex64(std::uint64_t v) {
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(v));
  return text;
}
}  // namespace

std::string ResultsDb::pairs_digest() {
  State& st = *state_;
  sqlite3_stmt* s = st.statement(
      "SELECT pair_id, a, b, ok, COALESCE(fingerprint, ''), COALESCE(error, '') FROM pairs");
  std::uint64_t sum = 0;
  for (int code; (code = sqlite3_step(s)) != SQLITE_DONE;) {
    if (code != SQLITE_ROW) st.fail(code, "cannot read the pairs");
    // The fields, each ended by a 0 byte, hashed as one string.
    std::string fields = std::to_string(sqlite3_column_int64(s, 0)) + '\0';
    for (int column = 1; column <= 5; ++column) fields += column_text(s, column) + '\0';
    sum += content_hash64(fields);
  }
  sqlite3_reset(s);
  return hex64(sum);
}

std::string ResultsDb::digest_sum(const std::vector<std::string>& digests) {
  std::uint64_t sum = 0;
  for (const std::string& d : digests) {
    if (d.size() != 16 || d.find_first_not_of("0123456789abcdef") != std::string::npos) {
      throw std::invalid_argument("not a pairs digest: '" + d + "'");
    }
    sum += std::stoull(d, nullptr, 16);
  }
  return hex64(sum);
}

ResultsDb ResultsDb::open_read_only(const std::string& path) {
  std::error_code error;
  if (!fs::is_regular_file(path, error)) throw std::runtime_error(path + ": missing");
  return ResultsDb(open_existing(path, SQLITE_OPEN_READONLY, path));
}

void ResultsDb::flush() {
  State& st = *state_;
  if (st.in_transaction && std::chrono::steady_clock::now() - st.last_commit >= kFlushInterval) st.commit();
}

void ResultsDb::add_pair(int index, const eval::PairFile& file) {
  State& st = *state_;
  st.begin();
  st.vacate(index);
  Row(st, st.statement("INSERT INTO pairs VALUES " + placeholders(20)))
      .integer(index)
      .text(file.a.id)
      .text(file.b.id)
      .integer(1)
      .null()
      .text(file.a.model_class)
      .text(file.b.model_class)
      .integer(file.scored ? 1 : 0)
      .integer(static_cast<long long>(file.a.features.size()))
      .integer(static_cast<long long>(file.b.features.size()))
      .integer(file.electors)
      .integer(file.mirror_electors)
      .integer(file.tree_nodes)
      .integer(file.truncated ? 1 : 0)
      .text(file.truncation_reason)
      .integer(file.search.step)
      .real(file.search.epsilon_c)
      .real(file.search.epsilon_rd)
      .integer(file.search.elector_min_level)
      .text(file.fingerprint)
      .insert();
  insert_features(st, file.a);
  insert_features(st, file.b);
  for (const auto& [method, result] : file.methods) {
    insert_matches(st, index, method, result.pairs, &eval::PairMatch::votes);
    if (result.counts) insert_counts(st, index, method, *result.counts);
  }
  for (const LevelStatistics& l : file.levels) {
    Row row(st, st.statement("INSERT INTO levels VALUES " + placeholders(7 + kPruningTestCount)));
    row.integer(index).integer(l.level).integer(l.candidates);
    for (const std::int64_t r : l.rejected) row.integer(r);
    row.integer(l.t4_degenerate).integer(l.tree_nodes).integer(l.pairs_in_sets).integer(l.correct_pairs);
    row.insert();
  }
  st.pair_added();
}

void ResultsDb::add_failed_pair(int index, const std::string& a, const std::string& b,
                                const std::string& error) {
  State& st = *state_;
  st.begin();
  st.vacate(index);
  Row row(st, st.statement("INSERT INTO pairs VALUES " + placeholders(20)));
  row.integer(index).text(a).text(b).integer(0).text(error);
  for (int k = 0; k < 15; ++k) row.null();
  row.insert();
  st.pair_added();
}

void ResultsDb::add_models(const std::vector<eval::ModelRecord>& records) {
  State& st = *state_;
  st.begin();
  for (const eval::ModelRecord& r : records) {
    Row row(st, st.statement("INSERT INTO models VALUES " + placeholders(12)));
    row.text(r.id).text(r.model_class).text(r.mesh).integer(r.ok ? 1 : 0);
    if (r.ok) {
      row.null().null().integer(r.features).integer(r.junctions).integer(r.landmarks);
      row.integer(r.labelled_features).real(r.coverage).text(r.skeleton_cache_key);
    } else {
      row.text(r.stage).text(r.reason);
      for (int k = 0; k < 6; ++k) row.null();
    }
    row.insert();
  }
  st.commit();
}

void ResultsDb::add_collection_entry(const eval::CollectionEntry& e) {
  State& st = *state_;
  st.begin();
  sqlite3_stmt* find = st.statement("SELECT pair_id FROM pairs WHERE a = ? AND b = ?");
  sqlite3_bind_text(find, 1, e.a.c_str(), static_cast<int>(e.a.size()), SQLITE_TRANSIENT);
  sqlite3_bind_text(find, 2, e.b.c_str(), static_cast<int>(e.b.size()), SQLITE_TRANSIENT);
  if (sqlite3_step(find) != SQLITE_ROW) {
    throw std::runtime_error(st.path + ": the collection stage answers pair " + e.a + "__" + e.b +
                             ", which the database does not hold");
  }
  const int pair_id = sqlite3_column_int(find, 0);
  sqlite3_reset(find);
  const eval::Method method = eval::Method::kCollectionConsistency;
  insert_matches(st, pair_id, method, e.pairs, &eval::CollectionMatch::support);
  if (e.counts) insert_counts(st, pair_id, method, *e.counts);
  st.pair_added();
}

void ResultsDb::add_summary(const eval::Summary& s) {
  State& st = *state_;
  st.begin();
  // Which files accompany the database does not change it.
  nlohmann::json options = s.options;
  options.erase("outputs");
  const std::vector<std::pair<std::string, std::string>> run = {
      {"name", s.name},
      {"method", eval::name(s.method)},
      {"models", std::to_string(s.models)},
      {"pairs", std::to_string(s.pairs)},
      {"pairs_matched", std::to_string(s.pairs_matched)},
      {"scored_pairs", std::to_string(s.scored_pairs)},
      {"options", options.dump()}};
  for (const auto& [key, value] : run) {
    Row(st, st.statement("INSERT INTO run VALUES (?, ?)")).text(key).text(value).insert();
  }
  for (const auto& [method, figures] : s.methods) {
    const eval::MatchCounts& c = figures.pooled.counts;
    Row(st, st.statement("INSERT INTO method_figures VALUES " + placeholders(10)))
        .text(method)
        .integer(figures.pooled.pairs)
        .counts_and_ratios(c)
        .integer(figures.empty_pairs)
        .insert();
  }
  for (const auto& [classes, by_method] : s.classes) {
    for (const auto& [method, figures] : by_method) {
      const eval::MatchCounts& c = figures.counts;
      Row(st, st.statement("INSERT INTO class_figures VALUES " + placeholders(10)))
          .text(classes)
          .text(method)
          .integer(figures.pairs)
          .counts_and_ratios(c)
          .insert();
    }
  }
  st.commit();
}

void ResultsDb::scan_pairs(const std::function<void(ScannedPair&)>& visit) {
  State& st = *state_;
  // Three cursors in pair id order, merged: the pairs, their counts and their rated matches.
  sqlite3_stmt* pairs = st.statement(
      "SELECT pair_id, a, b, class_a, class_b, scored, truncated, electors FROM pairs"
      " WHERE ok = 1 ORDER BY pair_id");
  sqlite3_stmt* counts = st.statement(
      "SELECT pair_id, method_id, correct, judged, returned, ground_truth FROM pair_counts"
      " ORDER BY pair_id, method_id");
  sqlite3_stmt* matches = st.statement(
      "SELECT pair_id, method_id, confidence, verdict_id FROM matches WHERE method_id IN (?, ?)"
      " ORDER BY pair_id, method_id, rank");
  sqlite3_bind_int(matches, 1, method_id(eval::Method::kElectorsVoting));
  sqlite3_bind_int(matches, 2, method_id(eval::Method::kCollectionConsistency));
  const auto step = [&](sqlite3_stmt* s) {
    const int code = sqlite3_step(s);
    if (code != SQLITE_ROW && code != SQLITE_DONE) st.fail(code, "cannot read the pairs");
    return code == SQLITE_ROW;
  };
  const auto method_name = [&](int m) {
    if (m < 0 || m >= static_cast<int>(eval::kAllMethods.size())) {
      throw std::runtime_error(st.path + ": unknown method id " + std::to_string(m));
    }
    return eval::name(static_cast<eval::Method>(m));
  };
  bool more_counts = step(counts), more_matches = step(matches);
  while (step(pairs)) {
    ScannedPair p;
    p.id = sqlite3_column_int(pairs, 0);
    p.pair.a = column_text(pairs, 1);
    p.pair.b = column_text(pairs, 2);
    p.pair.class_a = column_text(pairs, 3);
    p.pair.class_b = column_text(pairs, 4);
    p.scored = sqlite3_column_int(pairs, 5) != 0;
    p.truncated = sqlite3_column_int(pairs, 6) != 0;
    p.electors = sqlite3_column_int64(pairs, 7);
    while (more_counts && sqlite3_column_int(counts, 0) < p.id) more_counts = step(counts);
    while (more_counts && sqlite3_column_int(counts, 0) == p.id) {
      eval::MatchCounts& c = p.pair.by_method[method_name(sqlite3_column_int(counts, 1))];
      c.correct = sqlite3_column_int(counts, 2);
      c.judged = sqlite3_column_int(counts, 3);
      c.returned = sqlite3_column_int(counts, 4);
      c.ground_truth = sqlite3_column_int(counts, 5);
      more_counts = step(counts);
    }
    // A scored pair rates the pairs of every rated method it has counts for (none returned: an
    // empty list).
    if (p.scored) {
      for (const eval::Method m : {eval::Method::kElectorsVoting, eval::Method::kCollectionConsistency}) {
        if (p.pair.by_method.count(eval::name(m))) p.pair.rated[eval::name(m)];
      }
    }
    while (more_matches && sqlite3_column_int(matches, 0) < p.id) more_matches = step(matches);
    while (more_matches && sqlite3_column_int(matches, 0) == p.id) {
      const auto rated = p.pair.rated.find(method_name(sqlite3_column_int(matches, 1)));
      if (rated != p.pair.rated.end()) {
        rated->second.push_back({sqlite3_column_double(matches, 2),
                                 static_cast<eval::Verdict>(sqlite3_column_int(matches, 3))});
      }
      more_matches = step(matches);
    }
    visit(p);
  }
  sqlite3_reset(pairs);
  sqlite3_reset(counts);
  sqlite3_reset(matches);
}

void ResultsDb::scan_answers(const std::vector<std::string>* models,
                             const std::function<void(const AnsweredPair&)>& visit) {
  State& st = *state_;
  const std::set<std::string> wanted = models != nullptr ? std::set<std::string>(models->begin(), models->end())
                                                         : std::set<std::string>{};
  constexpr int kBatch = 1024;
  long long after = std::numeric_limits<long long>::min();
  for (;;) {
    std::vector<AnsweredPair> batch;
    sqlite3_stmt* pairs = st.statement(
        "SELECT pair_id, a, b, scored, truncated, electors FROM pairs WHERE ok = 1 AND pair_id > ?"
        " ORDER BY pair_id LIMIT ?");
    sqlite3_bind_int64(pairs, 1, after);
    sqlite3_bind_int(pairs, 2, kBatch);
    int rows = 0;
    for (int code; (code = sqlite3_step(pairs)) != SQLITE_DONE;) {
      if (code != SQLITE_ROW) st.fail(code, "cannot read the pairs");
      ++rows;
      after = sqlite3_column_int64(pairs, 0);
      AnsweredPair r;
      r.a = column_text(pairs, 1);
      r.b = column_text(pairs, 2);
      if (models != nullptr && wanted.count(r.a) == 0 && wanted.count(r.b) == 0) continue;
      r.sequence = sqlite3_column_int(pairs, 0);
      r.scored = sqlite3_column_int(pairs, 3) != 0;
      r.truncated = sqlite3_column_int(pairs, 4) != 0;
      r.electors = sqlite3_column_int64(pairs, 5);
      batch.push_back(std::move(r));
    }
    sqlite3_reset(pairs);
    for (AnsweredPair& r : batch) {
      sqlite3_stmt* matches = st.statement(
          "SELECT p, q, votes FROM matches WHERE pair_id = ? AND method_id = ? ORDER BY rank");
      sqlite3_bind_int(matches, 1, r.sequence);
      sqlite3_bind_int(matches, 2, method_id(eval::Method::kElectorsVoting));
      while (sqlite3_step(matches) == SQLITE_ROW) {
        r.answer.pairs.push_back({sqlite3_column_int(matches, 0), sqlite3_column_int(matches, 1),
                                  sqlite3_column_int64(matches, 2)});
      }
      sqlite3_reset(matches);
      st.set_models(r.answer, r.a, r.b);
    }
    for (const AnsweredPair& r : batch) visit(r);
    if (rows < kBatch) break;
  }
}

void ResultsDb::scan_counts(
    eval::Method method,
    const std::function<void(const std::string&, const std::string&, const eval::MatchCounts&)>& visit) {
  State& st = *state_;
  sqlite3_stmt* s = st.statement(
      "SELECT p.a, p.b, c.correct, c.judged, c.returned, c.ground_truth FROM pair_counts c"
      " JOIN pairs p USING (pair_id) WHERE c.method_id = ? ORDER BY c.pair_id");
  sqlite3_bind_int(s, 1, method_id(method));
  for (int code; (code = sqlite3_step(s)) != SQLITE_DONE;) {
    if (code != SQLITE_ROW) st.fail(code, "cannot read the pair counts");
    eval::MatchCounts c;
    c.correct = sqlite3_column_int(s, 2);
    c.judged = sqlite3_column_int(s, 3);
    c.returned = sqlite3_column_int(s, 4);
    c.ground_truth = sqlite3_column_int(s, 5);
    visit(column_text(s, 0), column_text(s, 1), c);
  }
  sqlite3_reset(s);
}

ResultsDb::PairFigures ResultsDb::pair_figures() {
  State& st = *state_;
  PairFigures f;
  sqlite3_stmt* totals = st.statement(
      "SELECT COUNT(*), COALESCE(SUM(electors), 0), COALESCE(SUM(truncated), 0) FROM pairs WHERE ok = 1");
  if (sqlite3_step(totals) == SQLITE_ROW) {
    f.matched = sqlite3_column_int(totals, 0);
    f.electors = sqlite3_column_int64(totals, 1);
    f.truncated = sqlite3_column_int(totals, 2);
  }
  sqlite3_reset(totals);
  sqlite3_stmt* failed = st.statement("SELECT a, b, error FROM pairs WHERE ok = 0 ORDER BY pair_id");
  while (sqlite3_step(failed) == SQLITE_ROW) {
    f.failed_pairs.push_back({column_text(failed, 0), column_text(failed, 1), column_text(failed, 2)});
  }
  sqlite3_reset(failed);
  sqlite3_stmt* steps = st.statement(
      "SELECT search_step, COUNT(*) FROM pairs WHERE ok = 1 GROUP BY search_step ORDER BY search_step");
  while (sqlite3_step(steps) == SQLITE_ROW) {
    f.search_steps[sqlite3_column_int(steps, 0)] = sqlite3_column_int(steps, 1);
  }
  sqlite3_reset(steps);
  std::string sums;
  for (const std::string& name : level_column_names()) sums += ", SUM(" + name + ")";
  sqlite3_stmt* levels = st.statement("SELECT level" + sums + " FROM levels GROUP BY level ORDER BY level");
  while (sqlite3_step(levels) == SQLITE_ROW) {
    const LevelStatistics l = read_level(levels, 0);
    f.levels[l.level] = l;
  }
  sqlite3_reset(levels);
  return f;
}

void ResultsDb::drop_undecided() {
  State& st = *state_;
  // The stored pairs no one kept, and the features of models left in no matched pair.
  st.begin();
  for (const auto& [id, position] : st.pending) delete_pair_rows(st, id);
  st.pending.clear();
  st.exec("DELETE FROM features WHERE model_id NOT IN"
          " (SELECT a FROM pairs WHERE ok = 1 UNION SELECT b FROM pairs WHERE ok = 1);");
}

void ResultsDb::finish(const std::string& final_path) {
  State& st = *state_;
  drop_undecided();
  st.commit();
  for (auto& [sql, statement] : st.statements) sqlite3_reset(statement);  // none in progress
  const std::string temporary = final_path + ".vacuum";
  std::error_code error;
  fs::remove(temporary, error);
  // VACUUM INTO writes a fresh copy of the content in primary-key order: the same content gives
  // the same bytes, however the staging file grew.
  sqlite3_stmt* vacuum = st.statement("VACUUM INTO ?");
  sqlite3_bind_text(vacuum, 1, temporary.c_str(), static_cast<int>(temporary.size()), SQLITE_TRANSIENT);
  const int code = sqlite3_step(vacuum);
  if (code != SQLITE_DONE) {
    fs::remove(temporary, error);
    st.fail(code, "cannot write " + temporary);
  }
  const std::string staging = st.path;
  state_.reset();  // closes the staging database
  canonical_header(temporary);
  fsync_file(temporary);
  fs::rename(temporary, final_path, error);
  if (error) throw std::runtime_error(final_path + ": cannot move the results database into place: " + error.message());
  for (const std::string& f : staging_files(staging)) fs::remove(f, error);
}

}  // namespace evbatch::pipeline
