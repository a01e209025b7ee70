#include "evbatch/eval/score_pair.h"

#include <set>
#include <stdexcept>

namespace evbatch::eval {
namespace {

std::optional<double> ratio(long numerator, long denominator) {
  if (denominator == 0) return std::nullopt;
  return static_cast<double>(numerator) / static_cast<double>(denominator);
}

std::set<std::string> distinct_names(const std::vector<std::string>& labels, const char* which) {
  std::set<std::string> names;
  for (std::size_t f = 0; f < labels.size(); ++f) {
    if (labels[f].empty()) continue;
    if (!names.insert(labels[f]).second) {
      throw std::invalid_argument(std::string("score_pair: ") + which + ": name \"" + labels[f] +
                                  "\" labels more than one feature node (again at " +
                                  std::to_string(f) + ")");
    }
  }
  return names;
}

}  // namespace

MatchCounts& MatchCounts::operator+=(const MatchCounts& other) {
  correct += other.correct;
  judged += other.judged;
  returned += other.returned;
  ground_truth += other.ground_truth;
  return *this;
}

std::optional<double> MatchCounts::precision() const { return ratio(correct, judged); }
std::optional<double> MatchCounts::recall() const { return ratio(correct, ground_truth); }
std::optional<double> MatchCounts::strict_precision() const { return ratio(correct, returned); }

PairScore score_pair(const std::vector<std::string>& labels_a,
                     const std::vector<std::string>& labels_b,
                     const std::vector<std::pair<int, int>>& returned_pairs) {
  const std::set<std::string> names_a = distinct_names(labels_a, "labels_a");
  const std::set<std::string> names_b = distinct_names(labels_b, "labels_b");

  PairScore score;
  for (const std::string& name : names_a) score.counts.ground_truth += names_b.count(name);

  std::set<std::pair<int, int>> seen;
  score.verdicts.reserve(returned_pairs.size());
  for (std::size_t k = 0; k < returned_pairs.size(); ++k) {
    const auto [p, q] = returned_pairs[k];
    if (p < 0 || static_cast<std::size_t>(p) >= labels_a.size() || q < 0 ||
        static_cast<std::size_t>(q) >= labels_b.size()) {
      throw std::invalid_argument("score_pair: returned pair " + std::to_string(k) + " (" +
                                  std::to_string(p) + ", " + std::to_string(q) +
                                  ") out of range (models have " + std::to_string(labels_a.size()) +
                                  " and " + std::to_string(labels_b.size()) + " feature nodes)");
    }
    if (!seen.insert({p, q}).second) {
      throw std::invalid_argument("score_pair: returned pair " + std::to_string(k) + " (" +
                                  std::to_string(p) + ", " + std::to_string(q) + ") is repeated");
    }
    const std::string& name_p = labels_a[static_cast<std::size_t>(p)];
    const std::string& name_q = labels_b[static_cast<std::size_t>(q)];
    ++score.counts.returned;
    if (name_p.empty() && name_q.empty()) {
      score.verdicts.push_back(Verdict::kNotJudged);
      continue;
    }
    ++score.counts.judged;
    if (name_p == name_q) {
      ++score.counts.correct;
      score.verdicts.push_back(Verdict::kCorrect);
    } else {
      score.verdicts.push_back(Verdict::kWrong);
    }
  }
  return score;
}

}  // namespace evbatch::eval
