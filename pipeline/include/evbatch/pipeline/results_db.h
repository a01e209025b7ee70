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
// A database is also read back: a shard's is copied into the merged one (add_database), and a
// resumed run continues the staging file its interrupted predecessor left (reopen): the pairs
// whose inputs did not change are kept (keep_pair), the others dropped, and each kept or copied
// pair's outcome is read from it (outcome) instead of from a pair file.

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
  // pairs stay, as stored_pairs(), until keep_pair() takes one into the run or drop_pair() or
  // finish() drops it; one in the way of a pair id the run adds or keeps moves aside. Throws
  // std::runtime_error naming the file when it is not an intact results database of this schema.
  static ResultsDb reopen(const std::string& staging_path, const std::string& previous_final);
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

  // Copies every pair of the results database at `path` (a shard's) into this one and returns
  // them, by ascending id. Throws std::runtime_error naming `path` when it is not an intact results
  // database of this schema, or holds a pair this one has.
  std::vector<StoredPair> add_database(const std::string& path);

  // The outcome of ok pair `index` as this database holds it: what pair_outcome() makes of the
  // pair's file, without the file, at position `sequence`. Throws when there is no such pair.
  [[nodiscard]] PairOutcome outcome(int index, int sequence);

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
