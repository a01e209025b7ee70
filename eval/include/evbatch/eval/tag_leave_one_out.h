#pragma once
// Leave-one-out tagging over a finished run (paper §7): every model is tagged from the answers of
// all the other models it was matched with, and scored against its own labels. Pure: no I/O; the
// `tag --leave-one-out` command reads the pair files and writes the results.

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "evbatch/eval/tagging.h"

namespace evbatch::eval {

// One model of the run and what the others said about its features.
struct LeaveOneOutModel {
  std::string id;
  std::string model_class;
  std::vector<std::string> labels;  // own label per feature ("" = unlabelled)
  // Per training model id: the tag it gave each feature ("" = none).
  std::map<std::string, std::vector<std::string>> answers;
};

// Records one pair's answer in both directions: each returned (p, q) tags A's p with B's label of
// q and B's q with A's label of p. Throws std::invalid_argument for a feature index out of range.
void add_pair_answers(LeaveOneOutModel& a, LeaveOneOutModel& b,
                      const std::vector<std::pair<int, int>>& returned);

struct LeaveOneOutEntry {
  const LeaveOneOutModel* model = nullptr;  // into the input
  std::vector<std::string> training;        // training model ids, sorted
  TaggingResult tags;
  TaggingScore score;
};

struct LeaveOneOutResult {
  std::vector<LeaveOneOutEntry> models;          // by id
  TaggingScore overall;                          // pooled over all models
  std::map<std::string, TaggingScore> by_class;  // pooled per class
};

// Tags every model from its answers (tag_features) and scores it (score_tagging). The result
// points into `models`, which must outlive it.
[[nodiscard]] LeaveOneOutResult tag_leave_one_out(const std::map<std::string, LeaveOneOutModel>& models,
                                                  const TaggingOptions& options = {});

// Markdown: one row per model (model, class, training, correct, wrong, uncertain, accuracy), and
// one per class (class, correct, wrong, uncertain, accuracy, precision).
[[nodiscard]] std::string leave_one_out_models_markdown(const LeaveOneOutResult& result);
[[nodiscard]] std::string leave_one_out_classes_markdown(const LeaveOneOutResult& result);

}  // namespace evbatch::eval
