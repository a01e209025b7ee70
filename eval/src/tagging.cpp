#include "evbatch/eval/tagging.h"

#include <algorithm>
#include <optional>
#include <stdexcept>

#include "evbatch/eval/text_format.h"

namespace evbatch::eval {

void TaggingOptions::validate() const {
  if (!(min_majority_fraction >= 0.0 && min_majority_fraction <= 1.0)) {
    throw std::invalid_argument("tagging: min_majority_fraction must be in [0, 1]");
  }
}

TaggingResult tag_features(int feature_count,
                           const std::vector<std::vector<std::string>>& training_tags,
                           const TaggingOptions& options) {
  options.validate();
  if (feature_count < 0)
    throw std::invalid_argument("tagging.h tag_features: negative feature count");
  for (std::size_t t = 0; t < training_tags.size(); ++t) {
    if (static_cast<int>(training_tags[t].size()) != feature_count) {
      throw std::invalid_argument("tagging.h tag_features: training answer " + std::to_string(t) +
                                  " has " + std::to_string(training_tags[t].size()) +
                                  " tags, the new model has " + std::to_string(feature_count) +
                                  " features");
    }
  }
  TaggingResult result;
  result.training_size = static_cast<int>(training_tags.size());
  const double threshold = options.min_majority_fraction * result.training_size;
  result.features.resize(feature_count);
  for (int f = 0; f < feature_count; ++f) {
    std::map<std::string, int> counts;  // ordered by name: deterministic ties
    for (const auto& row : training_tags) {
      if (!row[f].empty()) ++counts[row[f]];
    }
    FeatureTag& out = result.features[f];
    for (const auto& [tag, votes] : counts) {
      out.votes.emplace_back(tag, votes);
      out.tagged_votes += votes;
    }
    std::stable_sort(out.votes.begin(), out.votes.end(),
                     [](const auto& x, const auto& y) { return x.second > y.second; });
    if (!out.votes.empty()) out.majority_votes = out.votes.front().second;
    const bool strong = !out.votes.empty() && out.majority_votes >= threshold;
    const bool tie = out.votes.size() >= 2 && out.votes[1].second == out.majority_votes;
    if (strong && tie) ++result.ties;
    if (strong && !tie) {
      out.tag = out.votes.front().first;
      out.uncertain = false;
      ++result.tagged;
    } else {
      ++result.uncertain;
    }
  }
  return result;
}

TagCounts& TagCounts::operator+=(const TagCounts& other) {
  correct += other.correct;
  wrong += other.wrong;
  uncertain += other.uncertain;
  return *this;
}

TaggingScore& TaggingScore::operator+=(const TaggingScore& other) {
  for (const auto& [label, counts] : other.by_label) by_label[label] += counts;
  labelled += other.labelled;
  unlabelled_tagged += other.unlabelled_tagged;
  unlabelled_uncertain += other.unlabelled_uncertain;
  return *this;
}

double TaggingScore::accuracy() const {
  return labelled.total() > 0 ? static_cast<double>(labelled.correct) / labelled.total() : -1.0;
}

double TaggingScore::precision() const {
  const long decided = labelled.correct + labelled.wrong;
  return decided > 0 ? static_cast<double>(labelled.correct) / decided : -1.0;
}

TaggingScore score_tagging(const TaggingResult& tagging,
                           const std::vector<std::string>& own_labels) {
  if (tagging.features.size() != own_labels.size()) {
    throw std::invalid_argument(
        "tagging.h score_tagging: " + std::to_string(tagging.features.size()) +
        " tagged features but " + std::to_string(own_labels.size()) + " labels");
  }
  TaggingScore score;
  for (std::size_t f = 0; f < own_labels.size(); ++f) {
    const FeatureTag& t = tagging.features[f];
    if (own_labels[f].empty()) {
      ++(t.uncertain ? score.unlabelled_uncertain : score.unlabelled_tagged);
      continue;
    }
    TagCounts& c = score.by_label[own_labels[f]];
    if (t.uncertain) {
      ++c.uncertain;
      ++score.labelled.uncertain;
    } else if (t.tag == own_labels[f]) {
      ++c.correct;
      ++score.labelled.correct;
    } else {
      ++c.wrong;
      ++score.labelled.wrong;
    }
  }
  return score;
}

namespace {
std::string ratio_text(long num, long den) {
  return format_ratio(den > 0 ? std::optional<double>(static_cast<double>(num) / den) : std::nullopt);
}

std::string row(const std::string& name, const TagCounts& c) {
  return "| " + markdown_cell(name) + " | " + std::to_string(c.correct) + " | " + std::to_string(c.wrong) + " | " +
         std::to_string(c.uncertain) + " | " + ratio_text(c.correct, c.total()) + " | " +
         ratio_text(c.correct, c.correct + c.wrong) + " |\n";
}
}  // namespace

std::string tagging_table_markdown(const TaggingScore& score) {
  std::string out =
      "| tag | correct | wrong | uncertain | accuracy | precision |\n"
      "|---|---:|---:|---:|---:|---:|\n";
  for (const auto& [label, counts] : score.by_label) out += row(label, counts);
  out += row("**all labelled**", score.labelled);
  out += "\nUnlabelled features: " + std::to_string(score.unlabelled_tagged) + " tagged, " +
         std::to_string(score.unlabelled_uncertain) +
         " uncertain. Accuracy = correct / all; precision = correct / (correct + wrong).\n";
  return out;
}

}  // namespace evbatch::eval
