#pragma once
// results.sqlite: the run's results as one SQLite database (schema and example queries in the
// README, "Results database"). It is written pair by pair while the run streams (WAL mode, one
// transaction per batch of pairs, at most 256 pairs or half a second), so no more than one batch
// of pair results is held; the models, the collection stage's answers and the pooled figures
// follow at the end. finish() rebuilds it with VACUUM INTO the final file: the same content gives
// the same bytes, whatever the thread count, a resume or a merge.
//
// Tables: run, methods, verdicts, models, features, pairs, matches, pair_counts, levels,
// method_figures, class_figures; views match_details and pair_count_details give matches and
// counts with names. No timings: those stay in summary.json.
//
// A database is also read back: a shard's is copied into the merged one (add_database), a
// resumed run continues the staging file its interrupted predecessor left (reopen: the pairs
// whose inputs did not change are kept, keep_pair, the others dropped), and the outputs after the
// pair stage (the collection stage, tables, summary.json, the report) are made from it by the
// scans below, whether its pairs were matched, kept or copied.

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "evbatch/eval/run_files.h"
#include "evbatch/pipeline/pair_stage.h"

namespace evbatch::pipeline {

// The schema version written to run(key = 'schema').
inline constexpr int kResultsDbSchema = 1;

class ResultsDb {
 public:
  // Creates `staging_path` (replacing an older one, and its -wal / -shm files) with the schema.
  // Throws std::runtime_error naming the file.
  static ResultsDb create(const std::string& staging_path);
  // Continues the staging database of an interrupted run, or a copy of a finished run's
  // `previous_final` when no staging file is there (neither: an empty one, as create()). What
  // described the whole run (models, figures, the collection stage's answers) is removed; its
  // pairs stay, as stored_pairs(), until keep_pair() takes one into the run or drop_pair(),
  // drop_undecided() or finish() drops it; one in the way of a pair id the run adds or keeps moves aside. Throws
  // std::runtime_error naming the file when it is not an intact results database of this schema.
  static ResultsDb reopen(const std::string& staging_path, const std::string& previous_final);
  // Opens a finished results database (a shard's) to read it: the scans only. Throws
  // std::runtime_error naming the file when it is not an intact results database of this schema.
  static ResultsDb open_read_only(const std::string& path);
  ResultsDb(ResultsDb&&) noexcept;
  ResultsDb& operator=(ResultsDb&&) noexcept;
  ~ResultsDb();

  // One pair of the run, in the run's pair order: `index` is its position in the run's pair list.
  void add_pair(int index, const eval::PairFile& file);
  // Nothing more is waiting to be added: commits what was added (unless the last commit was a
  // moment ago), so that a run killed while it waits for more loses none of it.
  void flush();
  // A pair that could not be matched.
  void add_failed_pair(int index, const std::string& a, const std::string& b, const std::string& error);
  void add_models(const std::vector<eval::ModelRecord>& records);
  // The collection stage's answer of one pair (matched to its pair by the model ids).
  void add_collection_entry(const eval::CollectionEntry& entry);
  // The pooled figures and the run's description (summary.json without its timings).
  void add_summary(const eval::Summary& summary);
  // A pair a database holds: its id there, its models, and its fingerprint (ok pairs) or error.
  struct StoredPair {
    int id = 0;
    std::string a, b;
    bool ok = false;
    std::string fingerprint;
    std::string error;
  };
  [[nodiscard]] const std::vector<StoredPair>& stored_pairs() const;
  // Takes stored pair `stored` (its position in stored_pairs()) into the run as pair `index`:
  // its inputs are unchanged. Free when the pair keeps its id (the same models as before).
  void keep_pair(int stored, int index);
  // Removes stored pair `stored` (its pair is matched again).
  void drop_pair(int stored);
  // Removes every stored pair neither kept nor dropped (a pair the run no longer has), and the
  // features of models in no matched pair: after the pair stage, before anything reads the
  // database back. finish() does it too.
  void drop_undecided();

  // Copies every pair of the results database at `path` (a shard's) into this one and returns
  // them, by ascending id; with `collection_answers`, the collection stage's answers of those
  // pairs too. Throws std::runtime_error naming `path` when it is not an intact results database
  // of this schema, or holds a pair this one has.
  std::vector<StoredPair> add_database(const std::string& path, bool collection_answers = false);
  // Removes every collection-stage answer (a merge that runs the stage itself).
  void drop_collection_answers();
  // A digest of the pairs this database holds (ids, models, fingerprints or errors): the sum
  // over its pairs of a hash of each (content_hash64), as 16 hex digits, so the digests of disjoint databases
  // add up (digest_sum) to the digest of their union. The collection stage's answers made from
  // a set of shards record it, and a merge checks it against its own pairs.
  [[nodiscard]] std::string pairs_digest();
  [[nodiscard]] static std::string digest_sum(const std::vector<std::string>& digests);

  // --- What the outputs read back: the tables, summary.json, the collection stage and the
  // report are made from the database, one pair at a time, whether its pairs came from this
  // run, a resumed one or a merge of shards.

  // An ok pair as the tables and the report read it.
  struct ScannedPair {
    int id = 0;
    // Its models and classes, counts per method (scored pairs), and each returned pair's
    // confidence and verdict for electors voting and the collection stage (scored pairs).
    eval::ScoredPair pair;
    bool scored = false;
    bool truncated = false;
    std::int64_t electors = 0;
  };
  // Calls `visit` with every ok pair by ascending id (the visitor must not write to the
  // database).
  void scan_pairs(const std::function<void(ScannedPair&)>& visit);

  // Calls `visit` with every ok pair's answer (electors voting's pairs, the models' feature
  // counts and labels) by ascending id; with `models` set, only with those one of whose models is
  // in it. Reads a batch of pairs at a time and holds no statement open while visiting, so the
  // visitor may add to the database (the collection stage does).
  void scan_answers(const std::vector<std::string>* models,
                    const std::function<void(const AnsweredPair&)>& visit);

  // The counts of `method` for each scored pair that has them: visit(a, b, counts), by pair id.
  void scan_counts(eval::Method method,
                   const std::function<void(const std::string&, const std::string&, const eval::MatchCounts&)>& visit);

  // The pair stage's figures over every pair the database holds.
  struct PairFigures {
    int matched = 0;  // ok pairs
    std::vector<eval::Summary::FailedPair> failed_pairs;  // by pair id
    std::map<int, LevelStatistics> levels;                // summed, by level
    std::map<int, int> search_steps;                      // ok pairs per answering step
    std::int64_t electors = 0;
    int truncated = 0;
  };
  [[nodiscard]] PairFigures pair_figures();

  // Commits, writes the canonical copy to `final_path` (atomically: a temporary and a rename) and
  // removes the staging files. The database is spent.
  void finish(const std::string& final_path);

  // The staging files a run may leave behind when killed: `staging_path` and its -wal, -shm and
  // -journal files.
  [[nodiscard]] static std::vector<std::string> staging_files(const std::string& staging_path);

  struct State;  // the open database and its prepared statements (results_db.cpp)

 private:
  explicit ResultsDb(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

}  // namespace evbatch::pipeline
