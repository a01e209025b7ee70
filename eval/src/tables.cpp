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

std::vector<Row> class_rows(const TableFigures& figures, const std::vector<std::string>& methods,
                            const std::string& undefined) {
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
  for (const auto& [key, counts] : figures.classes()) add_rows(key, counts.methods);
  std::map<std::string, PooledCounts> all;
  for (const std::string& method : methods) all[method] = figures.pooled(method);
  add_rows("all", all);
  return rows;
}

std::vector<Row> method_rows(const TableFigures& figures, const std::vector<std::string>& methods,
                             const std::string& undefined) {
  require_distinct(methods, "method_table", "method");
  std::vector<Row> rows;
  for (const std::string& method : methods) {
    const PooledCounts pooled = figures.pooled(method);
    rows.push_back(
        concat({method, std::to_string(pooled.pairs)}, count_cells(pooled.counts, undefined)));
  }
  return rows;
}

// The figures of `pairs`, folded in order.
TableFigures fold(const std::vector<ScoredPair>& pairs, const std::vector<double>& thresholds = {},
                  int min_shared = 4) {
  TableFigures figures(thresholds, min_shared);
  for (const ScoredPair& pair : pairs) figures.add(pair);
  return figures;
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

TableFigures::TableFigures(std::vector<double> thresholds, int min_shared)
    : thresholds_(std::move(thresholds)), min_shared_(min_shared) {}

void TableFigures::add(const ScoredPair& pair) {
  ClassCounts& c = classes_[class_key(pair.class_a, pair.class_b)];
  ++c.pairs;
  for (const auto& [method, counts] : pair.by_method) {
    PooledCounts& pooled = methods_[method];
    ++pooled.pairs;
    pooled.counts += counts;
    PooledCounts& in_class = c.methods[method];
    ++in_class.pairs;
    in_class.counts += counts;
    if (counts.returned == 0 && counts.ground_truth >= min_shared_) {
      empty_[method].push_back(pair.a + "__" + pair.b);
    }
  }
  for (const auto& [method, list] : pair.rated) {
    rated_.insert(method);
    const auto counts = pair.by_method.find(method);
    if (counts == pair.by_method.end()) continue;
    Curve& curve = curves_[method];
    if (!curve.scored) {
      curve.scored = true;
      for (const double t : thresholds_) curve.points.push_back({t});
    }
    curve.ground_truth += counts->second.ground_truth;
    for (ConfidencePoint& point : curve.points) {
      for (const RatedVerdict& r : list) {
        if (r.confidence < point.threshold) continue;
        ++point.kept;
        point.correct += r.verdict == Verdict::kCorrect ? 1 : 0;
        point.judged += r.verdict == Verdict::kNotJudged ? 0 : 1;
      }
    }
  }
}

PooledCounts TableFigures::pooled(const std::string& method) const {
  const auto it = methods_.find(method);
  return it == methods_.end() ? PooledCounts{} : it->second;
}

bool TableFigures::rated(const std::string& method) const { return rated_.count(method) > 0; }

std::vector<ConfidencePoint> TableFigures::confidence_curve(const std::string& method) const {
  const auto it = curves_.find(method);
  if (it == curves_.end()) return {};
  std::vector<ConfidencePoint> points = it->second.points;
  for (ConfidencePoint& point : points) point.ground_truth = it->second.ground_truth;
  return points;
}

std::vector<std::string> TableFigures::empty_pairs(const std::string& method) const {
  const auto it = empty_.find(method);
  return it == empty_.end() ? std::vector<std::string>{} : it->second;
}

PooledCounts pool_counts(const std::vector<ScoredPair>& pairs, const std::string& method) {
  return fold(pairs).pooled(method);
}

std::string class_key(const std::string& class_a, const std::string& class_b) {
  return std::min(class_a, class_b) + "|" + std::max(class_a, class_b);
}

std::map<std::string, ClassCounts> class_counts(const std::vector<ScoredPair>& pairs) {
  return fold(pairs).classes();
}

PairMatrix::PairMatrix(const std::vector<std::string>& model_ids) {
  const std::set<std::string> ids(model_ids.begin(), model_ids.end());  // sorted, distinct
  ids_.assign(ids.begin(), ids.end());
  cells_.assign(ids_.size() * ids_.size(), std::string());
  direct_.assign(cells_.size(), 0);
}

std::size_t PairMatrix::position(const std::string& id) const {
  const auto it = std::lower_bound(ids_.begin(), ids_.end(), id);
  if (it == ids_.end() || *it != id) {
    throw std::invalid_argument("pair_matrix_markdown: model \"" + id + "\" is not in model_ids");
  }
  return static_cast<std::size_t>(it - ids_.begin());
}

void PairMatrix::add(const std::string& a, const std::string& b, const MatchCounts& counts) {
  const std::size_t row = position(a), column = position(b), n = ids_.size();
  if (direct_[row * n + column]) {
    throw std::invalid_argument("pair_matrix_markdown: pair (" + a + ", " + b + ") is scored twice");
  }
  if (row == column) return;
  const std::string text = format_ratio(counts.precision()) + "/" + format_ratio(counts.recall());
  cells_[row * n + column] = text;
  direct_[row * n + column] = 1;
  if (!direct_[column * n + row]) cells_[column * n + row] = text;
}

std::string PairMatrix::markdown() const {
  Row header = {"model"};
  header.insert(header.end(), ids_.begin(), ids_.end());
  std::vector<Row> rows;
  const std::size_t n = ids_.size();
  for (std::size_t r = 0; r < n; ++r) {
    Row row = {ids_[r]};
    row.insert(row.end(), cells_.begin() + static_cast<std::ptrdiff_t>(r * n),
               cells_.begin() + static_cast<std::ptrdiff_t>((r + 1) * n));
    rows.push_back(std::move(row));
  }
  return markdown_table(header, rows);
}

std::string pair_matrix_markdown(const std::vector<ScoredPair>& pairs,
                                 const std::vector<std::string>& model_ids,
                                 const std::string& method) {
  const std::set<std::string> ids(model_ids.begin(), model_ids.end());
  (void)index_pairs(pairs, ids, "pair_matrix_markdown");  // ids known, no pair twice
  PairMatrix matrix(model_ids);
  for (const ScoredPair& pair : pairs) {
    const auto counts = pair.by_method.find(method);
    if (counts != pair.by_method.end()) matrix.add(pair.a, pair.b, counts->second);
  }
  return matrix.markdown();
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

std::string class_table_markdown(const TableFigures& figures, const std::vector<std::string>& methods) {
  return markdown_table(concat({"classes", "method", "pairs"}, kCountHeaderMarkdown),
                        class_rows(figures, methods, "-"));
}

std::string class_table_csv(const TableFigures& figures, const std::vector<std::string>& methods) {
  return csv_table(concat({"classes", "method", "pairs"}, kCountHeaderCsv),
                   class_rows(figures, methods, ""));
}

std::string class_table_markdown(const std::vector<ScoredPair>& pairs,
                                 const std::vector<std::string>& methods) {
  return class_table_markdown(fold(pairs), methods);
}

std::string class_table_csv(const std::vector<ScoredPair>& pairs,
                            const std::vector<std::string>& methods) {
  return class_table_csv(fold(pairs), methods);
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

std::string method_table_markdown(const TableFigures& figures, const std::vector<std::string>& methods) {
  return markdown_table(concat({"method", "pairs"}, kCountHeaderMarkdown),
                        method_rows(figures, methods, "-"));
}

std::string method_table_csv(const TableFigures& figures, const std::vector<std::string>& methods) {
  return csv_table(concat({"method", "pairs"}, kCountHeaderCsv), method_rows(figures, methods, ""));
}

std::string method_table_markdown(const std::vector<ScoredPair>& pairs,
                                  const std::vector<std::string>& methods) {
  return method_table_markdown(fold(pairs), methods);
}

std::string method_table_csv(const std::vector<ScoredPair>& pairs,
                             const std::vector<std::string>& methods) {
  return method_table_csv(fold(pairs), methods);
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
  return fold(pairs, {}, min_shared).empty_pairs(method);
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
  return fold(pairs, thresholds).confidence_curve(method);
}

namespace {

std::pair<Row, std::vector<Row>> confidence_rows(const TableFigures& figures,
                                                 const std::vector<std::string>& methods,
                                                 const std::string& undefined) {
  Row header = {"confidence >="};
  std::vector<std::vector<ConfidencePoint>> curves;
  for (const std::string& method : methods) {
    if (!figures.rated(method)) continue;
    header.push_back(method + " kept");
    header.push_back(method + " precision");
    header.push_back(method + " recall");
    curves.push_back(figures.confidence_curve(method));
  }
  const std::vector<double>& thresholds = figures.thresholds();
  std::vector<Row> rows;
  for (std::size_t t = 0; t < thresholds.size(); ++t) {
    Row row = {format_fixed(thresholds[t], 2)};
    for (const std::vector<ConfidencePoint>& curve : curves) {
      const ConfidencePoint point = t < curve.size() ? curve[t] : ConfidencePoint{thresholds[t]};
      row.push_back(std::to_string(point.kept));
      row.push_back(format_ratio(point.precision(), undefined));
      row.push_back(format_ratio(point.recall(), undefined));
    }
    rows.push_back(std::move(row));
  }
  return {header, rows};
}

}  // namespace

std::string confidence_table_markdown(const TableFigures& figures, const std::vector<std::string>& methods) {
  const auto [header, rows] = confidence_rows(figures, methods, "-");
  return markdown_table(header, rows);
}

std::string confidence_table_csv(const TableFigures& figures, const std::vector<std::string>& methods) {
  const auto [header, rows] = confidence_rows(figures, methods, "");
  return csv_table(header, rows);
}

std::string confidence_table_markdown(const std::vector<ScoredPair>& pairs,
                                      const std::vector<std::string>& methods,
                                      const std::vector<double>& thresholds) {
  return confidence_table_markdown(fold(pairs, thresholds), methods);
}

std::string confidence_table_csv(const std::vector<ScoredPair>& pairs,
                                 const std::vector<std::string>& methods,
                                 const std::vector<double>& thresholds) {
  return confidence_table_csv(fold(pairs, thresholds), methods);
}

}  // namespace evbatch::eval
