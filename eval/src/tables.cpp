#include "evbatch/eval/tables.h"

#include <algorithm>
#include <set>
#include <stdexcept>
#include <string_view>
#include <utility>

#include "evbatch/eval/text_format.h"

namespace evbatch::eval {
namespace {

using Row = std::vector<std::string>;

std::string markdown_table(const Row& header, const std::vector<Row>& rows) {
  const auto line = [](const Row& cells) {
    std::string text = "|";
    for (const std::string& cell : cells) text += " " + markdown_cell(cell) + " |";
    return text + "\n";
  };
  std::string text = line(header);
  text += "|";
  for (std::size_t i = 0; i < header.size(); ++i) text += " --- |";
  text += "\n";
  for (const Row& row : rows) text += line(row);
  return text;
}

// Appends one CSV line of `cells` to `text`.
void append_csv_line(std::string& text, const Row& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i > 0) text += ",";
    text += csv_field(cells[i]);
  }
  text += "\n";
}

std::string csv_table(const Row& header, const std::vector<Row>& rows) {
  std::string text;
  append_csv_line(text, header);
  for (const Row& row : rows) append_csv_line(text, row);
  return text;
}

// Counts then ratios; `undefined` is what an undefined ratio prints as.
Row count_cells(const MatchCounts& counts, const std::string& undefined) {
  return {std::to_string(counts.correct),
          std::to_string(counts.judged),
          std::to_string(counts.returned),
          std::to_string(counts.ground_truth),
          format_ratio(counts.precision(), undefined),
          format_ratio(counts.recall(), undefined),
          format_ratio(counts.strict_precision(), undefined)};
}

Row concat(Row head, const Row& tail) {
  head.insert(head.end(), tail.begin(), tail.end());
  return head;
}

const Row kCountHeaderMarkdown = {"correct",   "judged", "returned",        "ground truth",
                                  "precision", "recall", "strict precision"};
const Row kCountHeaderCsv = {"correct",   "judged", "returned",        "ground_truth",
                             "precision", "recall", "strict_precision"};

void require_distinct(const std::vector<std::string>& values, const std::string& function,
                      const std::string& what) {
  std::set<std::string> seen;
  for (const std::string& value : values) {
    if (!seen.insert(value).second) {
      throw std::invalid_argument(function + ": " + what + " \"" + value + "\" is listed twice");
    }
  }
}

// Index of every scored (a, b), keyed by views of the pairs' own ids (no copies: the per-pair
// tables of a large run index hundreds of thousands of pairs); checks ids against model_ids and
// rejects pairs scored twice.
using PairIndex = std::map<std::pair<std::string_view, std::string_view>, const ScoredPair*>;
PairIndex index_pairs(const std::vector<ScoredPair>& pairs, const std::set<std::string>& model_ids,
                      const std::string& function) {
  PairIndex index;
  for (const ScoredPair& pair : pairs) {
    for (const std::string* id : {&pair.a, &pair.b}) {
      if (model_ids.count(*id) == 0) {
        throw std::invalid_argument(function + ": pair (" + pair.a + ", " + pair.b +
                                    ") names model \"" + *id + "\", which is not in model_ids");
      }
    }
    if (!index.emplace(std::make_pair(std::string_view(pair.a), std::string_view(pair.b)), &pair).second) {
      throw std::invalid_argument(function + ": pair (" + pair.a + ", " + pair.b +
                                  ") is scored twice");
    }
  }
  return index;
}

std::vector<Row> class_rows(const std::vector<ScoredPair>& pairs,
                            const std::vector<std::string>& methods, const std::string& undefined) {
  require_distinct(methods, "class_table", "method");
  std::vector<Row> rows;
  const auto add_rows = [&](const std::string& label, const std::map<std::string, PooledCounts>& by_method) {
    for (const std::string& method : methods) {
      const auto it = by_method.find(method);
      const PooledCounts pooled = it != by_method.end() ? it->second : PooledCounts{};
      rows.push_back(concat({label, method, std::to_string(pooled.pairs)},
                            count_cells(pooled.counts, undefined)));
    }
  };
  for (const auto& [key, counts] : class_counts(pairs)) add_rows(key, counts.methods);
  std::map<std::string, PooledCounts> all;
  for (const std::string& method : methods) all[method] = pool_counts(pairs, method);
  add_rows("all", all);
  return rows;
}

std::vector<Row> method_rows(const std::vector<ScoredPair>& pairs,
                             const std::vector<std::string>& methods,
                             const std::string& undefined) {
  require_distinct(methods, "method_table", "method");
  std::vector<Row> rows;
  for (const std::string& method : methods) {
    const PooledCounts pooled = pool_counts(pairs, method);
    rows.push_back(
        concat({method, std::to_string(pooled.pairs)}, count_cells(pooled.counts, undefined)));
  }
  return rows;
}

std::vector<Row> level_rows(const std::vector<LevelStatistics>& levels, const std::string& undefined) {
  std::vector<LevelStatistics> sorted = levels;
  std::sort(sorted.begin(), sorted.end(),
            [](const LevelStatistics& x, const LevelStatistics& y) { return x.level < y.level; });
  std::vector<Row> rows;
  for (std::size_t i = 0; i < sorted.size(); ++i) {
    const LevelStatistics& s = sorted[i];
    if (i > 0 && sorted[i - 1].level == s.level) {
      throw std::invalid_argument("level_table: level " + std::to_string(s.level) +
                                  " is listed twice");
    }
    const std::optional<double> share =
        s.pairs_in_sets == 0 ? std::nullopt
                             : std::optional<double>(static_cast<double>(s.correct_pairs) /
                                                     static_cast<double>(s.pairs_in_sets));
    rows.push_back({std::to_string(s.level), std::to_string(s.tree_nodes),
                    std::to_string(s.pairs_in_sets), std::to_string(s.correct_pairs),
                    format_ratio(share, undefined)});
  }
  return rows;
}

}  // namespace

PooledCounts pool_counts(const std::vector<ScoredPair>& pairs, const std::string& method) {
  PooledCounts pooled;
  for (const ScoredPair& pair : pairs) {
    const auto it = pair.by_method.find(method);
    if (it == pair.by_method.end()) continue;
    ++pooled.pairs;
    pooled.counts += it->second;
  }
  return pooled;
}

std::string class_key(const std::string& class_a, const std::string& class_b) {
  return std::min(class_a, class_b) + "|" + std::max(class_a, class_b);
}

std::map<std::string, ClassCounts> class_counts(const std::vector<ScoredPair>& pairs) {
  std::map<std::string, ClassCounts> out;
  for (const ScoredPair& pair : pairs) {
    ClassCounts& c = out[class_key(pair.class_a, pair.class_b)];
    ++c.pairs;
    for (const auto& [method, counts] : pair.by_method) {
      PooledCounts& pooled = c.methods[method];
      ++pooled.pairs;
      pooled.counts += counts;
    }
  }
  return out;
}

std::string pair_matrix_markdown(const std::vector<ScoredPair>& pairs,
                                 const std::vector<std::string>& model_ids,
                                 const std::string& method) {
  const std::set<std::string> ids(model_ids.begin(), model_ids.end());  // sorted, distinct
  const auto index = index_pairs(pairs, ids, "pair_matrix_markdown");
  const auto cell = [&](const std::string& row, const std::string& column) -> std::string {
    if (row == column) return "";
    auto it = index.find({row, column});
    if (it == index.end()) it = index.find({column, row});
    if (it == index.end()) return "";
    const auto counts = it->second->by_method.find(method);
    if (counts == it->second->by_method.end()) return "";
    return format_ratio(counts->second.precision()) + "/" + format_ratio(counts->second.recall());
  };
  Row header = {"model"};
  header.insert(header.end(), ids.begin(), ids.end());
  std::vector<Row> rows;
  for (const std::string& row_id : ids) {
    Row row = {row_id};
    for (const std::string& column_id : ids) row.push_back(cell(row_id, column_id));
    rows.push_back(std::move(row));
  }
  return markdown_table(header, rows);
}

std::string pair_matrix_csv(const std::vector<ScoredPair>& pairs,
                            const std::vector<std::string>& model_ids,
                            const std::vector<std::string>& methods) {
  require_distinct(methods, "pair_matrix_csv", "method");
  const std::set<std::string> ids(model_ids.begin(), model_ids.end());
  const auto index = index_pairs(pairs, ids, "pair_matrix_csv");  // sorted by (a, b)
  // Line by line into the text: a row of cells per pair would hold several times the table.
  std::string text;
  append_csv_line(text, concat({"a", "b", "method"}, kCountHeaderCsv));
  for (const auto& [key, pair] : index) {
    for (const std::string& method : methods) {
      const auto counts = pair->by_method.find(method);
      if (counts == pair->by_method.end()) continue;
      append_csv_line(text, concat({pair->a, pair->b, method}, count_cells(counts->second, "")));
    }
  }
  return text;
}

std::string pair_matrix_csv(const std::vector<ScoredPair>& pairs,
                            const std::vector<std::string>& model_ids, const std::string& method) {
  return pair_matrix_csv(pairs, model_ids, std::vector<std::string>{method});
}

std::string class_table_markdown(const std::vector<ScoredPair>& pairs,
                                 const std::vector<std::string>& methods) {
  return markdown_table(concat({"classes", "method", "pairs"}, kCountHeaderMarkdown),
                        class_rows(pairs, methods, "-"));
}

std::string class_table_csv(const std::vector<ScoredPair>& pairs,
                            const std::vector<std::string>& methods) {
  return csv_table(concat({"classes", "method", "pairs"}, kCountHeaderCsv),
                   class_rows(pairs, methods, ""));
}

std::string level_table_markdown(const std::vector<LevelStatistics>& levels) {
  return markdown_table(
      {"level", "tree nodes", "pairs in sets", "correct pairs in sets", "correct share"},
      level_rows(levels, "-"));
}

std::string level_table_csv(const std::vector<LevelStatistics>& levels) {
  return csv_table(
      {"level", "tree_nodes", "pairs_in_sets", "correct_pairs_in_sets", "correct_share"},
      level_rows(levels, ""));
}

std::string method_table_markdown(const std::vector<ScoredPair>& pairs,
                                  const std::vector<std::string>& methods) {
  return markdown_table(concat({"method", "pairs"}, kCountHeaderMarkdown),
                        method_rows(pairs, methods, "-"));
}

std::string method_table_csv(const std::vector<ScoredPair>& pairs,
                             const std::vector<std::string>& methods) {
  return csv_table(concat({"method", "pairs"}, kCountHeaderCsv), method_rows(pairs, methods, ""));
}

std::optional<double> PooledCoverage::share() const {
  if (landmarks == 0) return std::nullopt;
  return static_cast<double>(labelled) / static_cast<double>(landmarks);
}

std::optional<double> PooledCoverage::labelled_per_model() const {
  if (models == 0) return std::nullopt;
  return static_cast<double>(labelled) / models;
}

PooledCoverage pool_coverage(const std::vector<ModelCoverage>& models) {
  PooledCoverage pooled;
  for (const ModelCoverage& m : models) {
    if (m.landmarks == 0) continue;
    ++pooled.models;
    pooled.landmarks += m.landmarks;
    pooled.labelled += m.labelled;
  }
  return pooled;
}

namespace {
std::vector<Row> coverage_rows(std::vector<ModelCoverage> models, const std::string& undefined) {
  std::sort(models.begin(), models.end(),
            [](const ModelCoverage& x, const ModelCoverage& y) { return x.id < y.id; });
  std::vector<Row> rows;
  for (const ModelCoverage& m : models) {
    if (m.landmarks == 0) continue;
    rows.push_back({m.id, m.model_class, std::to_string(m.landmarks), std::to_string(m.labelled),
                    format_fixed(static_cast<double>(m.labelled) / m.landmarks)});
  }
  const PooledCoverage pooled = pool_coverage(models);
  rows.push_back({"all (" + std::to_string(pooled.models) + " models)", "",
                  std::to_string(pooled.landmarks), std::to_string(pooled.labelled),
                  format_ratio(pooled.share(), undefined)});
  rows.push_back({"labelled per model", "", "", "",
                  format_ratio(pooled.labelled_per_model(), undefined)});
  return rows;
}
const Row kCoverageHeader = {"model", "class", "landmarks", "labelled", "coverage"};
}  // namespace

std::string coverage_table_markdown(const std::vector<ModelCoverage>& models) {
  return markdown_table(kCoverageHeader, coverage_rows(models, "-"));
}

std::string coverage_table_csv(const std::vector<ModelCoverage>& models) {
  return csv_table(kCoverageHeader, coverage_rows(models, ""));
}

namespace {
std::vector<Row> search_step_rows(const std::map<int, int>& pairs_per_step,
                                  const std::string& undefined) {
  long total = 0;
  for (const auto& [step, count] : pairs_per_step) total += count;
  std::vector<Row> rows;
  for (const auto& [step, count] : pairs_per_step) {
    rows.push_back({std::to_string(step), std::to_string(count),
                    format_ratio(total > 0 ? std::optional<double>(static_cast<double>(count) / total)
                                           : std::nullopt,
                                 undefined)});
  }
  return rows;
}
const Row kSearchStepHeader = {"search step", "pairs", "share"};
}  // namespace

std::string search_step_table_markdown(const std::map<int, int>& pairs_per_step) {
  return markdown_table(kSearchStepHeader, search_step_rows(pairs_per_step, "-"));
}

std::string search_step_table_csv(const std::map<int, int>& pairs_per_step) {
  return csv_table(kSearchStepHeader, search_step_rows(pairs_per_step, ""));
}

std::vector<std::string> empty_pairs(const std::vector<ScoredPair>& pairs,
                                     const std::string& method, int min_shared) {
  std::vector<std::string> out;
  for (const ScoredPair& pair : pairs) {
    const auto it = pair.by_method.find(method);
    if (it == pair.by_method.end()) continue;
    if (it->second.returned == 0 && it->second.ground_truth >= min_shared) {
      out.push_back(pair.a + "__" + pair.b);
    }
  }
  return out;
}

std::optional<double> ConfidencePoint::precision() const {
  if (judged == 0) return std::nullopt;
  return static_cast<double>(correct) / static_cast<double>(judged);
}

std::optional<double> ConfidencePoint::recall() const {
  if (ground_truth == 0) return std::nullopt;
  return static_cast<double>(correct) / static_cast<double>(ground_truth);
}

std::vector<ConfidencePoint> confidence_curve(const std::vector<ScoredPair>& pairs,
                                              const std::string& method,
                                              const std::vector<double>& thresholds) {
  long ground_truth = 0;
  bool rated = false;
  for (const ScoredPair& pair : pairs) {
    const auto counts = pair.by_method.find(method);
    if (counts == pair.by_method.end() || pair.rated.count(method) == 0) continue;
    ground_truth += counts->second.ground_truth;
    rated = true;
  }
  std::vector<ConfidencePoint> curve;
  if (!rated) return curve;
  for (double threshold : thresholds) {
    ConfidencePoint point;
    point.threshold = threshold;
    point.ground_truth = ground_truth;
    for (const ScoredPair& pair : pairs) {
      const auto list = pair.rated.find(method);
      if (list == pair.rated.end() || pair.by_method.count(method) == 0) continue;
      for (const RatedVerdict& r : list->second) {
        if (r.confidence < threshold) continue;
        ++point.kept;
        point.correct += r.verdict == Verdict::kCorrect ? 1 : 0;
        point.judged += r.verdict == Verdict::kNotJudged ? 0 : 1;
      }
    }
    curve.push_back(point);
  }
  return curve;
}

namespace {
std::vector<std::string> rated_methods(const std::vector<ScoredPair>& pairs,
                                       const std::vector<std::string>& methods) {
  std::vector<std::string> out;
  for (const std::string& method : methods) {
    for (const ScoredPair& pair : pairs) {
      if (pair.rated.count(method)) {
        out.push_back(method);
        break;
      }
    }
  }
  return out;
}

std::pair<Row, std::vector<Row>> confidence_rows(const std::vector<ScoredPair>& pairs,
                                                 const std::vector<std::string>& methods,
                                                 const std::vector<double>& thresholds,
                                                 const std::string& undefined) {
  const std::vector<std::string> rated = rated_methods(pairs, methods);
  Row header = {"confidence >="};
  std::vector<std::vector<ConfidencePoint>> curves;
  for (const std::string& method : rated) {
    header.push_back(method + " kept");
    header.push_back(method + " precision");
    header.push_back(method + " recall");
    curves.push_back(confidence_curve(pairs, method, thresholds));
  }
  std::vector<Row> rows;
  for (std::size_t t = 0; t < thresholds.size(); ++t) {
    Row row = {format_fixed(thresholds[t], 2)};
    for (const std::vector<ConfidencePoint>& curve : curves) {
      row.push_back(std::to_string(curve[t].kept));
      row.push_back(format_ratio(curve[t].precision(), undefined));
      row.push_back(format_ratio(curve[t].recall(), undefined));
    }
    rows.push_back(std::move(row));
  }
  return {header, rows};
}
}  // namespace

std::string confidence_table_markdown(const std::vector<ScoredPair>& pairs,
                                      const std::vector<std::string>& methods,
                                      const std::vector<double>& thresholds) {
  const auto [header, rows] = confidence_rows(pairs, methods, thresholds, "-");
  return markdown_table(header, rows);
}

std::string confidence_table_csv(const std::vector<ScoredPair>& pairs,
                                 const std::vector<std::string>& methods,
                                 const std::vector<double>& thresholds) {
  const auto [header, rows] = confidence_rows(pairs, methods, thresholds, "");
  return csv_table(header, rows);
}

}  // namespace evbatch::eval
