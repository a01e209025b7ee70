#pragma once
// Result tables as strings (Markdown and CSV); the pipeline writes them to files. Pure: no I/O.
// Numbers use format_fixed (3 decimals, '.', locale-independent); undefined ratios print "-" in
// Markdown and an empty field in CSV. Model ids and class names sort by byte value.

#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "evbatch/core/electors_search.h"
#include "evbatch/eval/score_pair.h"

namespace evbatch::eval {

// One returned pair's confidence (in [0, 1]; what it is depends on the method: a vote share
// for electors voting, a support share for the collection stage) and its verdict.
struct RatedVerdict {
  double confidence = 0.0;
  Verdict verdict = Verdict::kNotJudged;
};

// The scores of one matched model pair, per method ("electors_voting", "best_elector", ...).
struct ScoredPair {
  std::string a, b;              // model ids
  std::string class_a, class_b;  // animal families ("horse")
  std::map<std::string, MatchCounts> by_method;
  // Per method that rates its pairs: each returned pair's confidence and verdict.
  std::map<std::string, std::vector<RatedVerdict>> rated;
};

struct PooledCounts {
  long pairs = 0;  // model pairs that have a score for the method
  MatchCounts counts;
};

// Sums the counts of `method` over the model pairs that have it.
[[nodiscard]] PooledCounts pool_counts(const std::vector<ScoredPair>& pairs,
                                       const std::string& method);

// The key of a class pair: both class names in order, joined by '|' ("canine|feline").
[[nodiscard]] std::string class_key(const std::string& class_a, const std::string& class_b);

struct ClassCounts {
  long pairs = 0;                               // scored model pairs of the class pair
  std::map<std::string, PooledCounts> methods;  // per method that scored any of them
};

// Per class pair (class_key): the scored pairs and each method's pooled counts. The class table
// and summary.json's "classes" both read it.
[[nodiscard]] std::map<std::string, ClassCounts> class_counts(const std::vector<ScoredPair>& pairs);

// One point of a method's precision/recall-by-confidence curve: the pairs with confidence >= t.
struct ConfidencePoint {
  double threshold = 0.0;
  long kept = 0;          // returned pairs kept
  long correct = 0;
  long judged = 0;
  long ground_truth = 0;  // all ground-truth pairs of the pairs the method scored
  [[nodiscard]] std::optional<double> precision() const;
  [[nodiscard]] std::optional<double> recall() const;
};

// The figures of the tables and summary.json folded pair by pair (add): a run's pairs can stream
// into them (from its results database) instead of being held. The functions below that take a
// vector of pairs fold it into one of these.
class TableFigures {
 public:
  // Confidence curves at `thresholds` (ascending); empty pairs are those with >= min_shared
  // ground-truth pairs and nothing returned.
  explicit TableFigures(std::vector<double> thresholds = {}, int min_shared = 4);
  void add(const ScoredPair& pair);

  [[nodiscard]] const std::vector<double>& thresholds() const { return thresholds_; }
  // The pooled counts of `method` over the pairs that have it (zero when none).
  [[nodiscard]] PooledCounts pooled(const std::string& method) const;
  // Per class pair (class_key): the pairs and each method's pooled counts.
  [[nodiscard]] const std::map<std::string, ClassCounts>& classes() const { return classes_; }
  // Whether any pair rates its returned pairs for `method` (ScoredPair::rated).
  [[nodiscard]] bool rated(const std::string& method) const;
  // The method's precision/recall-by-confidence curve at thresholds(); empty unless a pair both
  // rates and scores it.
  [[nodiscard]] std::vector<ConfidencePoint> confidence_curve(const std::string& method) const;
  // The pairs (as "a__b", in the order added) `method` returned nothing for although they share
  // >= min_shared ground-truth pairs.
  [[nodiscard]] std::vector<std::string> empty_pairs(const std::string& method) const;

 private:
  struct Curve {
    long ground_truth = 0;
    bool scored = false;  // a pair rates and scores the method
    std::vector<ConfidencePoint> points;  // by threshold
  };
  std::vector<double> thresholds_;
  int min_shared_ = 4;
  std::map<std::string, PooledCounts> methods_;
  std::map<std::string, ClassCounts> classes_;
  std::set<std::string> rated_;
  std::map<std::string, Curve> curves_;
  std::map<std::string, std::vector<std::string>> empty_;
};

// The per-pair matrix of one method, filled pair by pair (add) and rendered by markdown(): rows
// and columns are the sorted model ids, cell "P/R". A pair fills cell (a, b) and, when (b, a)
// was not added itself, the mirror cell. Throws std::invalid_argument for an id not in
// model_ids or a pair added twice.
class PairMatrix {
 public:
  explicit PairMatrix(const std::vector<std::string>& model_ids);
  void add(const std::string& a, const std::string& b, const MatchCounts& counts);
  [[nodiscard]] std::string markdown() const;

 private:
  [[nodiscard]] std::size_t position(const std::string& id) const;
  std::vector<std::string> ids_;         // sorted, distinct
  std::vector<std::string> cells_;       // row-major
  std::vector<char> direct_;             // the cell was added as (row, column) itself
};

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

// The method and class tables (as above) from folded figures.
[[nodiscard]] std::string method_table_markdown(const TableFigures& figures,
                                                const std::vector<std::string>& methods);
[[nodiscard]] std::string method_table_csv(const TableFigures& figures,
                                           const std::vector<std::string>& methods);
[[nodiscard]] std::string class_table_markdown(const TableFigures& figures,
                                               const std::vector<std::string>& methods);
[[nodiscard]] std::string class_table_csv(const TableFigures& figures,
                                          const std::vector<std::string>& methods);

// One row per level (sorted) of the search statistics summed over model pairs (paper Tables 1
// and 2): level, tree nodes, pairs in sets, correct pairs in sets, correct share (= correct /
// pairs in sets). Throws std::invalid_argument on a repeated level.
[[nodiscard]] std::string level_table_markdown(const std::vector<LevelStatistics>& levels);
[[nodiscard]] std::string level_table_csv(const std::vector<LevelStatistics>& levels);

// One row per method (given order): method, pairs, the pooled counts, precision, recall, strict
// precision.
[[nodiscard]] std::string method_table_markdown(const std::vector<ScoredPair>& pairs,
                                                const std::vector<std::string>& methods);
[[nodiscard]] std::string method_table_csv(const std::vector<ScoredPair>& pairs,
                                           const std::vector<std::string>& methods);

// Landmark coverage of one model: how many of its landmarks label a feature node (the scoring
// protocol's step 1), the ceiling on the recall any matching can reach with its skeleton.
struct ModelCoverage {
  std::string id;
  std::string model_class;
  int landmarks = 0;  // landmarks in the model's file
  int labelled = 0;   // of those, landmarks that label a feature node within tau
};

// Coverage pooled over models with landmarks (models without any are not counted).
struct PooledCoverage {
  int models = 0;
  long landmarks = 0;
  long labelled = 0;
  [[nodiscard]] std::optional<double> share() const;               // labelled / landmarks
  [[nodiscard]] std::optional<double> labelled_per_model() const;  // labelled / models
};
[[nodiscard]] PooledCoverage pool_coverage(const std::vector<ModelCoverage>& models);

// One row per model with landmarks (sorted by id): model, class, landmarks, labelled, coverage;
// then an "all" row with the pooled figures and the mean labelled landmarks per model.
[[nodiscard]] std::string coverage_table_markdown(const std::vector<ModelCoverage>& models);
[[nodiscard]] std::string coverage_table_csv(const std::vector<ModelCoverage>& models);

// The curve of `method` at each threshold (ascending as given); empty when no pair rates it.
[[nodiscard]] std::vector<ConfidencePoint> confidence_curve(const std::vector<ScoredPair>& pairs,
                                                            const std::string& method,
                                                            const std::vector<double>& thresholds);

// Precision and recall when only the pairs with confidence >= t are kept, for each threshold t
// (ascending) and each method that rates its pairs: columns threshold, then per method its
// kept pairs, precision and recall (pooled; recall against all ground-truth pairs).
[[nodiscard]] std::string confidence_table_markdown(const std::vector<ScoredPair>& pairs,
                                                    const std::vector<std::string>& methods,
                                                    const std::vector<double>& thresholds);
[[nodiscard]] std::string confidence_table_csv(const std::vector<ScoredPair>& pairs,
                                               const std::vector<std::string>& methods,
                                               const std::vector<double>& thresholds);

// The confidence tables (as above) from folded figures, at their thresholds.
[[nodiscard]] std::string confidence_table_markdown(const TableFigures& figures,
                                                    const std::vector<std::string>& methods);
[[nodiscard]] std::string confidence_table_csv(const TableFigures& figures,
                                               const std::vector<std::string>& methods);

// Pairs per answering search step (0 = the paper's bounds, then each relaxed step; see
// core/match_feature_graphs.h): columns step, pairs, share of all pairs.
[[nodiscard]] std::string search_step_table_markdown(const std::map<int, int>& pairs_per_step);
[[nodiscard]] std::string search_step_table_csv(const std::map<int, int>& pairs_per_step);

// Model pairs a method returned nothing for although both models share >= min_shared labelled
// landmarks (ground-truth pairs), as "a__b", in the order given.
[[nodiscard]] std::vector<std::string> empty_pairs(const std::vector<ScoredPair>& pairs,
                                                   const std::string& method, int min_shared = 4);

}  // namespace evbatch::eval
