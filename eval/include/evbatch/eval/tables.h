#pragma once
// Result tables as strings (Markdown and CSV); the pipeline writes them to files. Pure: no I/O.
// Numbers use format_fixed (3 decimals, '.', locale-independent); undefined ratios print "-" in
// Markdown and an empty field in CSV. Model ids and class names sort by byte value.

#include <map>
#include <string>
#include <vector>

#include "evbatch/eval/score_pair.h"

namespace evbatch::eval {

// The scores of one matched model pair, per method ("electors_voting", "best_elector", ...).
struct ScoredPair {
  std::string a, b;              // model ids
  std::string class_a, class_b;  // animal families ("horse")
  std::map<std::string, MatchCounts> by_method;
};

// Elector statistics at one search-tree level, summed over model pairs (paper Tables 1 and 2).
struct LevelStats {
  int level = 0;                   // tree level (number of feature pairs in a set)
  long tree_nodes = 0;             // search-tree nodes (correspondence sets) at this level
  long pairs_in_sets = 0;          // feature pairs in those sets
  long correct_pairs_in_sets = 0;  // of those, correct ones (score_pair's kCorrect)
};

struct PooledCounts {
  long pairs = 0;  // model pairs that have a score for the method
  MatchCounts counts;
};

// Sums the counts of `method` over the model pairs that have it.
[[nodiscard]] PooledCounts pool_counts(const std::vector<ScoredPair>& pairs,
                                       const std::string& method);

// Per-pair matrix like the paper's Table 3 for one method: rows and columns are the sorted model
// ids, cell "P/R" ("0.910/0.850"; "-" for an undefined ratio). A pair fills cell (a, b) and, when
// (b, a) was not scored itself, the mirror cell (P and R are symmetric). The diagonal and pairs
// without the method stay empty. Throws std::invalid_argument for a pair naming an id not in
// model_ids or a pair scored twice.
[[nodiscard]] std::string pair_matrix_markdown(const std::vector<ScoredPair>& pairs,
                                               const std::vector<std::string>& model_ids,
                                               const std::string& method);

// Long format, one row per (pair, method) in order of (a, b) then method: header
// a,b,method,correct,judged,returned,ground_truth,precision,recall,strict_precision.
[[nodiscard]] std::string pair_matrix_csv(const std::vector<ScoredPair>& pairs,
                                          const std::vector<std::string>& model_ids,
                                          const std::string& method);
[[nodiscard]] std::string pair_matrix_csv(const std::vector<ScoredPair>& pairs,
                                          const std::vector<std::string>& model_ids,
                                          const std::vector<std::string>& methods);

// Pooled counts per unordered class pair ("cow|horse", names sorted) and method (in the given
// order), then one "all" row per method. Columns: classes, method, pairs, correct, judged,
// returned, ground_truth, precision, recall, strict_precision.
[[nodiscard]] std::string class_table_markdown(const std::vector<ScoredPair>& pairs,
                                               const std::vector<std::string>& methods);
[[nodiscard]] std::string class_table_csv(const std::vector<ScoredPair>& pairs,
                                          const std::vector<std::string>& methods);

// One row per level (sorted): level, tree nodes, pairs in sets, correct pairs in sets, correct
// share (= correct / pairs in sets). Throws std::invalid_argument on a repeated level.
[[nodiscard]] std::string level_table_markdown(const std::vector<LevelStats>& levels);
[[nodiscard]] std::string level_table_csv(const std::vector<LevelStats>& levels);

// One row per method (given order): method, pairs, the pooled counts, precision, recall, strict
// precision.
[[nodiscard]] std::string method_table_markdown(const std::vector<ScoredPair>& pairs,
                                                const std::vector<std::string>& methods);
[[nodiscard]] std::string method_table_csv(const std::vector<ScoredPair>& pairs,
                                           const std::vector<std::string>& methods);

}  // namespace evbatch::eval
