#pragma once
// Tagging shape components from a tagged training set (paper §7): a new model is matched with
// every training model; each of its feature nodes takes the majority tag of the training features
// it was matched to, and stays "uncertain" (untagged) when that majority is too weak. Pure: no
// I/O. The tags are the landmark names of docs/ground_truth.md.

#include <map>
#include <string>
#include <utility>
#include <vector>

namespace evbatch::eval {

struct TaggingOptions {
  // A feature is tagged only when its majority tag has at least this fraction of the training
  // set's size in votes (§7: "if the majority tag is less than half of the size of the training
  // set, we mark the feature as uncertain"). Unmatched answers count in the size, not as votes.
  double min_majority_fraction = 0.5;

  // Throws std::invalid_argument ("tagging: min_majority_fraction ...") outside [0, 1].
  void validate() const;
};

struct FeatureTag {
  std::string tag;  // the majority tag, or "" when uncertain
  bool uncertain = true;
  int majority_votes = 0;  // votes of the most voted tag (0 when no training model gave a tag)
  int tagged_votes = 0;    // training models that gave this feature any tag
  // Every tag that was voted for, with its votes, by descending votes then by name.
  std::vector<std::pair<std::string, int>> votes;
};

struct TaggingResult {
  std::vector<FeatureTag> features;  // per feature node of the new model
  int training_size = 0;             // training answers given
  int tagged = 0;
  int uncertain = 0;
  int ties = 0;  // features whose two best tags had equal votes at the threshold (uncertain)
};

// training_tags[t][f]: the tag that training model t's matched feature carries for the new
// model's feature f, or "" when f was not matched or matched an untagged feature. Every row must
// have feature_count entries (throws std::invalid_argument naming the row otherwise). A tie for
// the majority leaves the feature uncertain: the training set is not consistent about it.
[[nodiscard]] TaggingResult tag_features(int feature_count,
                                         const std::vector<std::vector<std::string>>& training_tags,
                                         const TaggingOptions& options = {});

struct TagCounts {
  long correct = 0;    // tagged with the feature's own label
  long wrong = 0;      // tagged with another label
  long uncertain = 0;  // left untagged
  [[nodiscard]] long total() const { return correct + wrong + uncertain; }
  TagCounts& operator+=(const TagCounts& other);
};

struct TaggingScore {
  std::map<std::string, TagCounts> by_label;  // keyed by the feature's own (true) label
  TagCounts labelled;                         // sum over by_label
  long unlabelled_tagged = 0;                 // features without an own label that were given a tag
  long unlabelled_uncertain = 0;              // features without an own label, left untagged
  TaggingScore& operator+=(const TaggingScore& other);
  // correct / labelled total, correct / (correct + wrong); -1 when the denominator is 0.
  [[nodiscard]] double accuracy() const;
  [[nodiscard]] double precision() const;
};

// Judges tags against the model's own labels (per feature, "" = unlabelled). Throws
// std::invalid_argument when the sizes differ.
[[nodiscard]] TaggingScore score_tagging(const TaggingResult& tagging,
                                         const std::vector<std::string>& own_labels);

// Markdown table: one row per label (sorted) and a total row; columns correct, wrong,
// uncertain, accuracy, precision. Deterministic.
[[nodiscard]] std::string tagging_table_markdown(const TaggingScore& score);

}  // namespace evbatch::eval
