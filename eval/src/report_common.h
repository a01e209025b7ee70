#pragma once
// Internals of the HTML report shared by its parts (index, pair pages, heatmap): reading the
// skeleton and display JSON with errors that name the file, the models and heatmap cells the pages
// draw, the page frame (style, head, figures) and method order. Internal to eval.

#include <Eigen/Core>
#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "evbatch/eval/method.h"
#include "evbatch/eval/render_report.h"
#include "evbatch/eval/run_files.h"
#include "report_svg.h"

namespace evbatch::eval::report_detail {
namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------------------------------------
// Inputs

// Member access that names the file and the member on failure.
inline const json& member(const json& object, const char* key, const fs::path& source) {
  if (!object.is_object() || !object.contains(key)) {
    throw std::runtime_error(source.string() + ": missing member \"" + key + "\"");
  }
  return object.at(key);
}

inline long long integer_or(const json& object, const char* key, long long fallback = 0) {
  if (!object.is_object()) return fallback;
  const auto it = object.find(key);
  return it != object.end() && it->is_number() ? it->get<long long>() : fallback;
}

struct Counts {
  long long correct = 0, judged = 0, returned = 0, ground_truth = 0, pairs = 0;
  std::optional<double> precision, recall, strict_precision;
};

// The counts of a method, pooled over `pairs` model pairs (-1: one pair).
inline Counts counts_of(const MatchCounts& m, long long pairs = -1) {
  Counts c;
  c.correct = m.correct;
  c.judged = m.judged;
  c.returned = m.returned;
  c.ground_truth = m.ground_truth;
  c.pairs = pairs;
  c.precision = m.precision();
  c.recall = m.recall();
  c.strict_precision = m.strict_precision();
  return c;
}

inline std::string ratio_text(const std::optional<double>& r) { return r ? fixed(*r, 3) : "&ndash;"; }

inline Eigen::Vector3d vector3(const json& value, const fs::path& source) {
  if (!value.is_array() || value.size() != 3) {
    throw std::runtime_error(source.string() + ": expected a 3-vector, got " + value.dump());
  }
  return {value[0].get<double>(), value[1].get<double>(), value[2].get<double>()};
}

// A model's record (models.json) and what the pages draw of it.
struct Model : ModelRecord {
  bool drawable = false;  // skeleton loaded
  std::vector<Eigen::Vector3d> nodes;
  std::vector<std::pair<int, int>> edges;
  ModelView view;
  Silhouette silhouette;
  bool has_display = false;  // its 3D display proxy is in assets/models/<id>.js
  json landmarks = json::array();  // [{name, position}] for the 3D view
};

struct Cell {
  std::string stem;  // pair file name without .json; empty for failed pairs
  bool failed = false;
  std::string reason;
  bool scored = false, truncated = false;
  long long electors = 0;
  // The counts of the heatmap's method (Heatmap::method) for the pair; none when it has none.
  // One method, not all: the index holds a cell for every pair of the run.
  std::optional<MatchCounts> counts;
  bool has_page = false;
};

// ---------------------------------------------------------------------------------------------
// Output

// Collects the report's files (paths under report/) with their sizes.
struct Writer {
  ReportResult* result;
  void write(const std::string& path, std::string text) const {
    result->bytes += static_cast<long long>(text.size());
    if (path.rfind("assets/", 0) == 0) {
      result->assets_bytes += static_cast<long long>(text.size());
    } else {
      result->largest_page_bytes = std::max(result->largest_page_bytes, text.size());
    }
    result->files[path] = std::move(text);
  }
};

inline constexpr const char* kStyle = R"css(
*{box-sizing:border-box}
body{font:14px/1.45 "DejaVu Sans",Helvetica,Arial,sans-serif;color:#1d2330;background:#f4f5f7;margin:0}
main{max-width:1260px;margin:0 auto;padding:18px 28px 40px}
h1{font-size:24px;margin:6px 0 4px}h2{font-size:18px;margin:28px 0 8px;border-bottom:2px solid #d9dde3;padding-bottom:4px}
h3{font-size:15px;margin:14px 0 6px}
a{color:#1f5fa8;text-decoration:none}a:hover{text-decoration:underline}
.sub{color:#5b6473;margin:0 0 10px}
.card{background:#fff;border:1px solid #dde1e6;border-radius:6px;padding:12px 16px;margin:10px 0}
.figs{display:flex;flex-wrap:wrap;gap:10px;margin:10px 0}
.fig{background:#fff;border:1px solid #dde1e6;border-radius:6px;padding:8px 14px;min-width:118px}
.fig b{display:block;font-size:20px}.fig span{color:#5b6473;font-size:12px}
table{border-collapse:collapse;background:#fff;font-size:13px}
th,td{border:1px solid #dde1e6;padding:3px 8px;text-align:right;white-space:nowrap}
th{background:#eef1f5;font-weight:600}td.l,th.l{text-align:left}
tr:nth-child(even) td{background:#fafbfc}
.ok{color:#1a7f37;font-weight:600}.bad{color:#c62828;font-weight:600}.nj{color:#7a8190}
.row{display:flex;flex-wrap:wrap;gap:18px;align-items:flex-start}
.legend{font-size:12px;color:#4a5262;margin:6px 0}
.sw{display:inline-block;width:12px;height:12px;vertical-align:-2px;margin:0 4px 0 10px;border:1px solid #888}
nav{font-size:13px;margin:4px 0 8px}nav a{margin-right:14px}
svg text{font-family:"DejaVu Sans",Helvetica,Arial,sans-serif}
.tabs>input{display:none}
.tabs>label{display:inline-block;padding:4px 12px;margin:0 4px 6px 0;border:1px solid #c5ccd6;border-radius:14px;background:#fff;cursor:pointer;font-size:13px}
.tabs>input:checked+label{background:#1f5fa8;color:#fff;border-color:#1f5fa8}
.ov{display:none}
.scroll{overflow-x:auto;max-width:100%}
)css";

inline std::string page_head(const std::string& title, const std::string& extra_style = "") {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
         "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>" +
         html_escape(title) + "</title>\n<style>" + kStyle + extra_style +
         "</style>\n</head>\n<body>\n<main>\n";
}

inline constexpr const char* kPageTail = "</main>\n</body>\n</html>\n";

inline std::string figure(const std::string& value, const std::string& caption) {
  return "<div class=\"fig\"><b>" + value + "</b><span>" + caption + "</span></div>";
}


// Precision against recall as the confidence threshold rises (summary.methods[m].confidence_curve),
// one line per method that rates its pairs; points carry their threshold in a tooltip.
inline std::string confidence_figure(const std::map<std::string, MethodSummary>& methods,
                                     const std::vector<std::string>& order) {
  static const char* const kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  const int width = 360, height = 260, left = 44, bottom = 36, top = 10, right = 12;
  const auto x_of = [&](double recall) { return left + recall * (width - left - right); };
  const auto y_of = [&](double precision) { return top + (1.0 - precision) * (height - top - bottom); };
  std::string lines, legend;
  int drawn = 0;
  for (const std::string& m : order) {
    const auto found = methods.find(m);
    if (found == methods.end() || found->second.confidence_curve.empty()) continue;
    const char* colour = kColours[drawn % 4];
    std::string points, dots;
    for (const MethodSummary::CurvePoint& p : found->second.confidence_curve) {
      if (!p.precision || !p.recall) continue;
      const double x = x_of(*p.recall), y = y_of(*p.precision);
      points += fixed(x, 1) + "," + fixed(y, 1) + " ";
      dots += "<circle cx=\"" + fixed(x, 1) + "\" cy=\"" + fixed(y, 1) + "\" r=\"3\" fill=\"" + colour +
              "\"><title>" + html_escape(method_title(m)) + ": confidence >= " +
              fixed(p.threshold, 2) + ", " + std::to_string(p.kept) + " pairs</title></circle>";
    }
    if (points.empty()) continue;
    lines += "<polyline fill=\"none\" stroke=\"" + std::string(colour) + "\" stroke-width=\"1.5\" points=\"" +
             points + "\"/>" + dots;
    legend += "<text x=\"" + std::to_string(left + 8) + "\" y=\"" + std::to_string(height - bottom - 8 - 14 * drawn) +
              "\" font-size=\"11\" fill=\"" + colour + "\">" + html_escape(method_title(m)) + "</text>";
    ++drawn;
  }
  if (drawn == 0) return "";
  std::string axes = "<rect x=\"" + std::to_string(left) + "\" y=\"" + std::to_string(top) + "\" width=\"" +
                     std::to_string(width - left - right) + "\" height=\"" +
                     std::to_string(height - top - bottom) + "\" fill=\"none\" stroke=\"#888\"/>";
  for (int k = 0; k <= 4; ++k) {
    const double v = k / 4.0;
    axes += "<text x=\"" + fixed(x_of(v), 1) + "\" y=\"" + std::to_string(height - bottom + 14) +
            "\" font-size=\"10\" text-anchor=\"middle\">" + fixed(v, 2) + "</text>";
    axes += "<text x=\"" + std::to_string(left - 4) + "\" y=\"" + fixed(y_of(v) + 3, 1) +
            "\" font-size=\"10\" text-anchor=\"end\">" + fixed(v, 2) + "</text>";
  }
  axes += "<text x=\"" + std::to_string((left + width) / 2) + "\" y=\"" + std::to_string(height - 4) +
          "\" font-size=\"11\" text-anchor=\"middle\">recall</text>";
  axes += "<text x=\"12\" y=\"" + std::to_string(height / 2) +
          "\" font-size=\"11\" text-anchor=\"middle\" transform=\"rotate(-90 12 " +
          std::to_string(height / 2) + ")\">precision</text>";
  return "<h2>Precision and recall by confidence</h2><svg width=\"" + std::to_string(width) +
         "\" height=\"" + std::to_string(height) +
         "\" role=\"img\" aria-label=\"precision against recall by confidence threshold\">" + axes +
         lines + legend +
         "</svg><p class=\"legend\">Each point keeps only the returned pairs whose confidence is at "
         "least a threshold (0 to 0.9; tables/confidence.md): electors voting's confidence is the "
         "pair's vote margin over the best competing pair in its row and column, the collection "
         "stage's the share of the largest possible support.</p>";
}

// Methods in a fixed, meaningful order: electors voting first, then the others by name.
inline std::vector<std::string> ordered_methods(const std::set<std::string>& names) {
  std::vector<std::string> out;
  const std::string first = name(Method::kElectorsVoting);
  if (names.count(first)) out.push_back(first);
  for (const std::string& n : names) {
    if (n != first) out.push_back(n);
  }
  return out;
}

inline std::string counts_row_cells(const Counts& c) {
  return "<td>" + ratio_text(c.precision) + "</td><td>" + ratio_text(c.recall) + "</td><td>" +
         ratio_text(c.strict_precision) + "</td><td>" + std::to_string(c.correct) + "</td><td>" +
         std::to_string(c.judged) + "</td><td>" + std::to_string(c.returned) + "</td><td>" +
         std::to_string(c.ground_truth) + "</td>";
}

inline constexpr const char* kCountsHeader =
    "<th title=\"correct / judged\">precision</th><th title=\"correct / ground truth\">recall</th>"
    "<th title=\"correct / returned\">strict precision</th><th>correct</th><th>judged</th>"
    "<th>returned</th><th>ground truth</th>";

inline std::string ratio_legend() {
  std::string out = "<svg width=\"230\" height=\"30\" role=\"img\" aria-label=\"colour scale\">";
  for (int i = 0; i < 20; ++i) {
    out += "<rect x=\"" + std::to_string(10 + i * 10) +
           "\" y=\"2\" width=\"10\" height=\"12\" fill=\"" + ratio_colour(i / 19.0) + "\"/>";
  }
  out +=
      "<text x=\"10\" y=\"27\" font-size=\"11\">0</text><text x=\"105\" y=\"27\" "
      "font-size=\"11\">0.5</text>"
      "<text x=\"200\" y=\"27\" font-size=\"11\">1</text></svg>";
  return out;
}

// ---------------------------------------------------------------------------------------------

}  // namespace evbatch::eval::report_detail
