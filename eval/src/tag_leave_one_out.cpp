#include "evbatch/eval/tag_leave_one_out.h"

#include <stdexcept>

#include "evbatch/eval/text_format.h"

namespace evbatch::eval {

namespace {

// Three decimals, or "-" for the -1 that TaggingScore returns without a denominator.
std::string ratio_text(double value) {
  return format_ratio(value < 0.0 ? std::nullopt : std::optional<double>(value));
}

}  // namespace

void add_pair_answers(LeaveOneOutModel& a, LeaveOneOutModel& b,
                      const std::vector<std::pair<int, int>>& returned) {
  std::vector<std::string> row_a(a.labels.size()), row_b(b.labels.size());
  for (const auto& [p, q] : returned) {
    if (p < 0 || p >= static_cast<int>(row_a.size()) || q < 0 || q >= static_cast<int>(row_b.size())) {
      throw std::invalid_argument("feature pair (" + std::to_string(p) + ", " + std::to_string(q) +
                                  ") out of range for " + a.id + " and " + b.id);
    }
    row_a[p] = b.labels[q];
    row_b[q] = a.labels[p];
  }
  a.answers[b.id] = std::move(row_a);
  b.answers[a.id] = std::move(row_b);
}

LeaveOneOutResult tag_leave_one_out(const std::map<std::string, LeaveOneOutModel>& models,
                                    const TaggingOptions& options) {
  LeaveOneOutResult result;
  for (const auto& [id, m] : models) {
    LeaveOneOutEntry entry;
    entry.model = &m;
    std::vector<std::vector<std::string>> rows;
    for (const auto& [train_id, row] : m.answers) {
      rows.push_back(row);
      entry.training.push_back(train_id);
    }
    entry.tags = tag_features(static_cast<int>(m.labels.size()), rows, options);
    entry.score = score_tagging(entry.tags, m.labels);
    result.overall += entry.score;
    result.by_class[m.model_class] += entry.score;
    result.models.push_back(std::move(entry));
  }
  return result;
}

std::string leave_one_out_models_markdown(const LeaveOneOutResult& result) {
  std::string out =
      "| model | class | training | correct | wrong | uncertain | accuracy |\n"
      "|---|---|---:|---:|---:|---:|---:|\n";
  for (const LeaveOneOutEntry& e : result.models) {
    const TagCounts& c = e.score.labelled;
    out += "| " + markdown_cell(e.model->id) + " | " + markdown_cell(e.model->model_class) + " | " +
           std::to_string(e.training.size()) + " | " + std::to_string(c.correct) + " | " +
           std::to_string(c.wrong) + " | " + std::to_string(c.uncertain) + " | " +
           ratio_text(e.score.accuracy()) + " |\n";
  }
  return out;
}

std::string leave_one_out_classes_markdown(const LeaveOneOutResult& result) {
  std::string out =
      "| class | correct | wrong | uncertain | accuracy | precision |\n"
      "|---|---:|---:|---:|---:|---:|\n";
  for (const auto& [name, score] : result.by_class) {
    const TagCounts& c = score.labelled;
    out += "| " + markdown_cell(name) + " | " + std::to_string(c.correct) + " | " +
           std::to_string(c.wrong) + " | " + std::to_string(c.uncertain) + " | " +
           ratio_text(score.accuracy()) + " | " + ratio_text(score.precision()) + " |\n";
  }
  return out;
}

}  // namespace evbatch::eval
