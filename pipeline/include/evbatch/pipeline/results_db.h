#pragma once
// results.sqlite: the run's results as one SQLite database (schema and example queries in the
// README, "Results database"). It is written pair by pair while the run streams (WAL mode, one
// transaction per batch of pairs), so no more than one batch of pair results is held; the models,
// the collection stage's answers and the pooled figures follow at the end. finish() rebuilds it
// with VACUUM INTO the final file: the same content gives the same bytes, whatever the thread
// count, a resume or a merge.
//
// Tables: run, methods, verdicts, models, features, pairs, matches, pair_counts, levels,
// method_figures, class_figures; views match_details and pair_count_details give matches and
// counts with names. No timings: those stay in summary.json.

#include <memory>
#include <string>
#include <vector>

#include "evbatch/eval/run_files.h"

namespace evbatch::pipeline {

// The schema version written to run(key = 'schema').
inline constexpr int kResultsDbSchema = 1;

class ResultsDb {
 public:
  // Creates `staging_path` (replacing an older one, and its -wal / -shm files) with the schema.
  // Throws std::runtime_error naming the file.
  static ResultsDb create(const std::string& staging_path);
  ResultsDb(ResultsDb&&) noexcept;
  ResultsDb& operator=(ResultsDb&&) noexcept;
  ~ResultsDb();

  // One pair of the run, in the run's pair order: `index` is its position in the run's pair list.
  void add_pair(int index, const eval::PairFile& file);
  // A pair that could not be matched.
  void add_failed_pair(int index, const std::string& a, const std::string& b, const std::string& error);
  void add_models(const std::vector<eval::ModelRecord>& records);
  // The collection stage's answer of one pair (matched to its pair by the model ids).
  void add_collection_entry(const eval::CollectionEntry& entry);
  // The pooled figures and the run's description (summary.json without its timings).
  void add_summary(const eval::Summary& summary);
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
