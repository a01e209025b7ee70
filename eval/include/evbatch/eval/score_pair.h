#pragma once
// Steps 2-3 of the scoring protocol (docs/ground_truth.md): judge the feature pairs returned for
// one model pair against the labels of both models. Pure: no I/O.

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace evbatch::eval {

// The counts behind every ratio. Sums over model pairs pool the counts (micro-averaging).
struct MatchCounts {
  long correct = 0;       // returned pairs whose two nodes carry the same name
  long judged = 0;        // returned pairs with at least one labelled node
  long returned = 0;      // all returned pairs
  long ground_truth = 0;  // names labelled in both models

  MatchCounts& operator+=(const MatchCounts& other);
  friend bool operator==(const MatchCounts& x, const MatchCounts& y) {
    return x.correct == y.correct && x.judged == y.judged && x.returned == y.returned &&
           x.ground_truth == y.ground_truth;
  }
  // Each is std::nullopt when its denominator is 0.
  [[nodiscard]] std::optional<double> precision() const;         // correct / judged
  [[nodiscard]] std::optional<double> recall() const;            // correct / ground_truth
  [[nodiscard]] std::optional<double> strict_precision() const;  // correct / returned
};

enum class Verdict { kCorrect, kWrong, kNotJudged };

struct PairScore {
  MatchCounts counts;
  std::vector<Verdict> verdicts;  // per returned pair, in input order
};

// labels_a / labels_b: per feature node of model A / B, a landmark name or "" (unlabelled); a
// non-empty name may appear at most once per model. returned_pairs: (feature of A, feature of B).
// Throws std::invalid_argument on an index out of range, a repeated pair or a repeated name.
[[nodiscard]] PairScore score_pair(const std::vector<std::string>& labels_a,
                                   const std::vector<std::string>& labels_b,
                                   const std::vector<std::pair<int, int>>& returned_pairs);

}  // namespace evbatch::eval
