#include "report_pair_page.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace evbatch::eval::report_detail {
namespace {

// Pair page

struct Panel {
  double x0, y0, width, height;
};

// Model-to-panel mapping: centred, uniform scale, optional mirror per axis (+1 / -1).
struct PanelMap {
  double ox = 0, oy = 0, scale = 1, uc = 0, vc = 0;
  int flip_u = 1, flip_v = 1;
  Eigen::Vector2d operator()(const Eigen::Vector2d& q) const {
    return {ox + flip_u * scale * (q.x() - uc), oy - flip_v * scale * (q.y() - vc)};
  }
};

PanelMap fit(const ModelView& view, const Panel& panel, int flip_u, int flip_v) {
  PanelMap m;
  const double pad = 18.0;
  const double eu = std::max(view.u_max - view.u_min, 1e-12),
               ev = std::max(view.v_max - view.v_min, 1e-12);
  m.scale = std::min((panel.width - 2 * pad) / eu, (panel.height - 2 * pad) / ev);
  m.uc = 0.5 * (view.u_min + view.u_max);
  m.vc = 0.5 * (view.v_min + view.v_max);
  m.ox = panel.x0 + 0.5 * panel.width;
  m.oy = panel.y0 + 0.5 * panel.height;
  m.flip_u = flip_u;
  m.flip_v = flip_v;
  return m;
}

std::string xy(const Eigen::Vector2d& p) { return fixed(p.x(), 1) + " " + fixed(p.y(), 1); }

struct Feature {
  std::string kind, label;
  Eigen::Vector3d position;
};

std::vector<Feature> features_of(const PairSide& side) {
  std::vector<Feature> out;
  for (const PairFeature& f : side.features) {
    out.push_back({feature_kind_name(f.kind), f.label,
                   Eigen::Vector3d(f.position[0], f.position[1], f.position[2])});
  }
  return out;
}

std::string feature_name(char prefix, int index, const Feature& f) {
  return std::string(1, prefix) + std::to_string(index) + " " +
         (f.label.empty() ? f.kind : f.label);
}

struct MatchedPair {
  int p, q;
  long long votes;
  std::string verdict;
  long long support = -1;          // the collection stage's support; -1 for other methods
  std::optional<double> confidence;  // when the method rates its pairs
};

// One method's answer as a page shows it.
struct PageMethod {
  std::vector<MatchedPair> pairs;
  std::optional<MatchCounts> counts;
};
using PageMethods = std::map<std::string, PageMethod>;  // by method name

// The pair file's methods, and the collection stage's answer for the pair when there is one.
PageMethods page_methods_of(const PairFile& pair, const CollectionEntry* collection) {
  PageMethods out;
  for (const auto& [method, result] : pair.methods) {
    PageMethod& page = out[name(method)];
    page.counts = result.counts;
    for (const PairMatch& m : result.pairs) {
      page.pairs.push_back({m.p, m.q, m.votes, verdict_name(m.verdict), -1, m.confidence});
    }
  }
  if (collection != nullptr) {
    PageMethod& page = out[name(Method::kCollectionConsistency)];
    page.counts = collection->counts;
    for (const CollectionMatch& m : collection->pairs) {
      page.pairs.push_back({m.p, m.q, 0, verdict_name(m.verdict), m.support, m.confidence});
    }
  }
  return out;
}

// Mirror B's view axes where the matched features run the other way in A's view.
std::pair<int, int> agreeing_flips(const Model& a, const Model& b, const std::vector<Feature>& fa,
                                   const std::vector<Feature>& fb,
                                   const std::vector<MatchedPair>& pairs) {
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> points;
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.q < 0 || m.p >= static_cast<int>(fa.size()) ||
        m.q >= static_cast<int>(fb.size()))
      continue;
    points.emplace_back(a.view.project(fa[m.p].position), b.view.project(fb[m.q].position));
  }
  if (points.size() < 2) return {1, 1};
  Eigen::Vector2d ma = Eigen::Vector2d::Zero(), mb = Eigen::Vector2d::Zero();
  for (const auto& [pa, pb] : points) ma += pa, mb += pb;
  ma /= static_cast<double>(points.size());
  mb /= static_cast<double>(points.size());
  double su = 0, sv = 0;
  for (const auto& [pa, pb] : points) {
    su += (pa.x() - ma.x()) * (pb.x() - mb.x());
    sv += (pa.y() - ma.y()) * (pb.y() - mb.y());
  }
  return {su < 0 ? -1 : 1, sv < 0 ? -1 : 1};
}

std::string draw_model_base(const Model& m, const std::vector<Feature>& features,
                            const PanelMap& map, char prefix, const std::string& side_class) {
  std::string out = "<g class=\"" + side_class + "\">";
  if (!m.silhouette.path.empty()) {
    const double sx = map.flip_u * map.scale * m.silhouette.cell,
                 sy = map.flip_v * map.scale * m.silhouette.cell;
    const double tx = map.ox + map.flip_u * map.scale * (m.view.u_min - map.uc);
    const double ty = map.oy - map.flip_v * map.scale * (m.view.v_max - map.vc);
    out += "<path fill=\"#d5dbe4\" shape-rendering=\"crispEdges\" transform=\"matrix(" +
           fixed(sx, 5) + " 0 0 " + fixed(sy, 5) + " " + fixed(tx, 2) + " " + fixed(ty, 2) +
           ")\" d=\"" + m.silhouette.path + "\"/>";
  }
  if (!m.edges.empty()) {
    out +=
        "<path fill=\"none\" stroke=\"#55606e\" stroke-width=\"1.6\" stroke-linecap=\"round\" d=\"";
    std::vector<Eigen::Vector2d> projected;
    projected.reserve(m.nodes.size());
    for (const Eigen::Vector3d& p : m.nodes) projected.push_back(map(m.view.project(p)));
    for (const auto& [i, j] : m.edges) out += "M" + xy(projected[i]) + "L" + xy(projected[j]);
    out += "\"/>";
  }
  for (std::size_t f = 0; f < features.size(); ++f) {
    const Eigen::Vector2d p = map(m.view.project(features[f].position));
    const bool junction = features[f].kind == "junction";
    out += "<circle cx=\"" + fixed(p.x(), 1) + "\" cy=\"" + fixed(p.y(), 1) + "\" r=\"" +
           (junction ? "6" : "5") + "\" fill=\"#a9afb8\" stroke=\"" + (junction ? "#333" : "#fff") +
           "\" stroke-width=\"" + (junction ? "2" : "1.2") + "\"><title>" +
           html_escape(feature_name(prefix, static_cast<int>(f), features[f])) +
           " (unmatched)</title></circle>";
    out += "<text x=\"" + fixed(p.x() + 7, 1) + "\" y=\"" + fixed(p.y() - 6, 1) +
           "\" font-size=\"10\" fill=\"#3a4150\">" + std::string(1, prefix) + std::to_string(f) +
           "</text>";
  }
  return out + "</g>";
}

std::string draw_overlay(int method_index, const std::vector<MatchedPair>& pairs, const Model& a,
                         const Model& b, const std::vector<Feature>& fa,
                         const std::vector<Feature>& fb, const PanelMap& ma, const PanelMap& mb) {
  std::string lines, marks;
  int k = 0;
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.q < 0 || m.p >= static_cast<int>(fa.size()) ||
        m.q >= static_cast<int>(fb.size()))
      continue;
    const std::string colour = match_colour(k++);
    const Eigen::Vector2d pa = ma(a.view.project(fa[m.p].position)),
                          pb = mb(b.view.project(fb[m.q].position));
    const std::string title = "<title>" +
                              html_escape(feature_name('p', m.p, fa[m.p]) + " \xe2\x86\x94 " +
                                          feature_name('q', m.q, fb[m.q]) + ": " +
                                          (m.support >= 0 ? "support " + std::to_string(m.support)
                                                          : std::to_string(m.votes) + " votes") +
                                          ", " + m.verdict) +
                              "</title>";
    lines += "<line x1=\"" + fixed(pa.x(), 1) + "\" y1=\"" + fixed(pa.y(), 1) + "\" x2=\"" +
             fixed(pb.x(), 1) + "\" y2=\"" + fixed(pb.y(), 1) + "\" stroke=\"" + colour +
             "\" stroke-width=\"1.4\" stroke-opacity=\"0.5\"/>";
    for (const Eigen::Vector2d& p : {pa, pb}) {
      if (m.verdict == "wrong") {
        marks +=
            "<rect class=\"wrong\" x=\"" + fixed(p.x() - 10, 1) + "\" y=\"" + fixed(p.y() - 10, 1) +
            "\" width=\"20\" height=\"20\" fill=\"none\" stroke=\"#e00000\" stroke-width=\"2.2\"/>";
      }
      marks += "<circle cx=\"" + fixed(p.x(), 1) + "\" cy=\"" + fixed(p.y(), 1) +
               "\" r=\"6.5\" fill=\"" + colour + "\" stroke=\"#fff\" stroke-width=\"1.4\">" +
               title + "</circle>";
    }
  }
  return "<g class=\"ov ov" + std::to_string(method_index) + "\">" + lines + marks + "</g>";
}

std::string correspondence_figure(const PageMethods& answers, const Model& a, const Model& b,
                                  const std::vector<Feature>& fa, const std::vector<Feature>& fb,
                                  const std::vector<std::string>& methods) {
  std::vector<std::vector<MatchedPair>> per_method;
  for (const std::string& m : methods) per_method.push_back(answers.at(m).pairs);
  std::vector<MatchedPair> orientation;
  for (const auto& pairs : per_method) {
    if (pairs.size() >= 2) {
      orientation = pairs;
      break;
    }
  }
  const auto [flip_u, flip_v] = agreeing_flips(a, b, fa, fb, orientation);
  const double width = 1200, height = 560;
  const Panel pa{0, 34, 585, height - 40}, pb{615, 34, 585, height - 40};
  const PanelMap ma = fit(a.view, pa, 1, 1), mb = fit(b.view, pb, flip_u, flip_v);

  std::string out = "<div class=\"tabs\">";
  for (std::size_t i = 0; i < methods.size(); ++i) {
    const std::string id = "m" + std::to_string(i);
    out += "<input type=\"radio\" name=\"method\" id=\"" + id + "\"" + (i == 0 ? " checked" : "") +
           "><label for=\"" + id + "\">" + html_escape(method_title(methods[i])) + " (" +
           std::to_string(per_method[i].size()) + " pairs)</label>";
  }
  out += "<svg class=\"corr\" viewBox=\"0 0 " + fixed(width, 0) + " " + fixed(height, 0) +
         "\" width=\"100%\" role=\"img\" aria-label=\"matched feature nodes\" "
         "style=\"background:#fff;border:1px solid "
         "#dde1e6;border-radius:6px\">";
  out += "<line x1=\"600\" y1=\"10\" x2=\"600\" y2=\"" + fixed(height - 10, 0) +
         "\" stroke=\"#e3e6ea\"/>";
  out += "<text x=\"16\" y=\"24\" font-size=\"15\" font-weight=\"600\">" + html_escape(a.id) +
         "</text><text x=\"631\" y=\"24\" font-size=\"15\" font-weight=\"600\">" +
         html_escape(b.id) + "</text>";
  if (flip_u < 0 || flip_v < 0) {
    out +=
        "<text x=\"1188\" y=\"24\" font-size=\"11\" fill=\"#7a8190\" text-anchor=\"end\">view "
        "mirrored " +
        std::string(flip_u < 0 ? "left-right" : "") + (flip_u < 0 && flip_v < 0 ? ", " : "") +
        (flip_v < 0 ? "up-down" : "") + " to follow the matches</text>";
  }
  out += draw_model_base(a, fa, ma, 'p', "model-a") + draw_model_base(b, fb, mb, 'q', "model-b");
  for (std::size_t i = 0; i < methods.size(); ++i) {
    out += draw_overlay(static_cast<int>(i), per_method[i], a, b, fa, fb, ma, mb);
  }
  out += "</svg></div>";
  out +=
      "<p class=\"legend\">Orthographic views along each model's principal axes (largest "
      "horizontal), mesh "
      "silhouette in light grey. Matched feature nodes share a colour and are joined by a line; "
      "<span style=\"color:#e00000;font-weight:600\">&#9633; red squares</span> mark wrong pairs "
      "(ground truth "
      "labels differ); grey nodes are unmatched; dark-ringed nodes are junctions.</p>";
  return out;
}

std::string vote_matrix(const PairFile& pair, const std::vector<Feature>& fa,
                        const std::vector<Feature>& fb, const std::vector<MatchedPair>& chosen,
                        const ReportOptions& options) {
  const std::vector<std::vector<std::int64_t>>& votes = pair.votes;
  const int np = static_cast<int>(fa.size()), nq = static_cast<int>(fb.size());
  if (np == 0 || nq == 0) return "<p>No feature nodes.</p>";
  long long max_votes = 0;
  std::vector<long long> v(static_cast<std::size_t>(np) * nq, 0);
  for (int p = 0; p < np && p < static_cast<int>(votes.size()); ++p) {
    for (int q = 0; q < nq && q < static_cast<int>(votes[p].size()); ++q) {
      v[static_cast<std::size_t>(p) * nq + q] = votes[p][q];
      max_votes = std::max(max_votes, v[static_cast<std::size_t>(p) * nq + q]);
    }
  }
  const int cell = std::clamp(560 / std::max(np, nq), 6, 24);
  const int left = 150, top = 120;
  const int width = left + nq * cell + 110, height = top + np * cell + 10;
  const bool tooltips = np * nq <= options.vote_tooltip_cells;
  auto short_label = [](const std::string& s) {
    return s.size() > 20 ? s.substr(0, 19) + "\xe2\x80\xa6" : s;
  };
  std::string out = "<svg width=\"" + std::to_string(width) + "\" height=\"" +
                    std::to_string(height) +
                    "\" role=\"img\" aria-label=\"vote matrix\" class=\"votes\">";
  const int font = std::min(11, cell);
  for (int p = 0; p < np; ++p) {
    out += "<text x=\"" + std::to_string(left - 4) + "\" y=\"" + fixed(top + (p + 0.72) * cell, 1) +
           "\" font-size=\"" + std::to_string(font) + "\" text-anchor=\"end\">" +
           html_escape(short_label(feature_name('p', p, fa[p]))) + "</text>";
  }
  for (int q = 0; q < nq; ++q) {
    const double x = left + (q + 0.72) * cell;
    out += "<text transform=\"translate(" + fixed(x, 1) + " " + std::to_string(top - 4) +
           ") rotate(-60)\" font-size=\"" + std::to_string(font) + "\">" +
           html_escape(short_label(feature_name('q', q, fb[q]))) + "</text>";
  }
  std::set<std::pair<int, int>> chosen_set;
  for (const MatchedPair& m : chosen) chosen_set.insert({m.p, m.q});
  std::string cells, truth, circles;
  for (int p = 0; p < np; ++p) {
    for (int q = 0; q < nq; ++q) {
      const long long n = v[static_cast<std::size_t>(p) * nq + q];
      const int x = left + q * cell, y = top + p * cell;
      const double fraction =
          max_votes > 0 ? static_cast<double>(n) / static_cast<double>(max_votes) : 0.0;
      if (n > 0) {  // zero-vote cells are the background rectangle
        cells += "<rect x=\"" + std::to_string(x) + "\" y=\"" + std::to_string(y) + "\" width=\"" +
                 std::to_string(cell) + "\" height=\"" + std::to_string(cell) + "\" fill=\"" +
                 vote_colour(fraction) + "\"";
        cells += tooltips ? "><title>p" + std::to_string(p) + " q" + std::to_string(q) + ": " +
                                std::to_string(n) + " votes</title></rect>"
                          : "/>";
      }
      if (cell >= 18 && n > 0) {
        cells += "<text x=\"" + fixed(x + 0.5 * cell, 1) + "\" y=\"" + fixed(y + 0.66 * cell, 1) +
                 "\" font-size=\"8\" text-anchor=\"middle\" fill=\"" +
                 (fraction > 0.55 ? "#fff" : "#234") + "\" pointer-events=\"none\">" +
                 std::to_string(n) + "</text>";
      }
      if (!fa[p].label.empty() && fa[p].label == fb[q].label) {
        truth +=
            "<rect x=\"" + fixed(x + 1.5, 1) + "\" y=\"" + fixed(y + 1.5, 1) + "\" width=\"" +
            fixed(cell - 3.0, 1) + "\" height=\"" + fixed(cell - 3.0, 1) +
            "\" fill=\"none\" stroke=\"#111\" stroke-width=\"1.2\" stroke-dasharray=\"2 1.5\"/>";
      }
      if (chosen_set.count({p, q})) {
        circles += "<circle class=\"chosen\" cx=\"" + fixed(x + 0.5 * cell, 1) + "\" cy=\"" +
                   fixed(y + 0.5 * cell, 1) + "\" r=\"" + fixed(0.5 * cell - 1.0, 1) +
                   "\" fill=\"none\" stroke=\"#ff6a00\" stroke-width=\"2.2\"/>";
      }
    }
  }
  out += "<rect x=\"" + std::to_string(left) + "\" y=\"" + std::to_string(top) + "\" width=\"" +
         std::to_string(nq * cell) + "\" height=\"" + std::to_string(np * cell) + "\" fill=\"" +
         vote_colour(0.0) + "\"/>";
  // Grid lines once per row and column rather than a stroke on every cell.
  std::string grid;
  for (int p = 1; p < np; ++p)
    grid += "M" + std::to_string(left) + " " + std::to_string(top + p * cell) + "h" +
            std::to_string(nq * cell);
  for (int q = 1; q < nq; ++q)
    grid += "M" + std::to_string(left + q * cell) + " " + std::to_string(top) + "v" +
            std::to_string(np * cell);
  out += "<g>" + cells + "</g><path fill=\"none\" stroke=\"#fff\" stroke-width=\"0.6\" d=\"" +
         grid + "\"/>" + truth + circles;
  out += "<rect x=\"" + std::to_string(left) + "\" y=\"" + std::to_string(top) + "\" width=\"" +
         std::to_string(nq * cell) + "\" height=\"" + std::to_string(np * cell) +
         "\" fill=\"none\" stroke=\"#888\"/></svg>";
  out += "<p class=\"legend\">Votes per feature pair (rows: " + html_escape("p = first model") +
         ", columns: q = second model), darker = more votes, maximum " + std::to_string(max_votes) +
         ". <span style=\"color:#ff6a00;font-weight:600\">&#9675; circles</span>: pairs chosen by "
         "electors voting; "
         "dashed squares: ground truth (same landmark label).</p>";
  return out;
}

std::string level_chart(const std::vector<LevelStatistics>& levels, int elector_min_level) {
  if (levels.empty()) return "<p>No search levels recorded.</p>";
  const int bar = 38, gap = 10, left = 12, top = 22, plot = 170;
  const int width = left + static_cast<int>(levels.size()) * (bar + gap) + 20,
            height = top + plot + 52;
  double max_log = 0.0;
  for (const LevelStatistics& l : levels)
    max_log = std::max(max_log, std::log10(1.0 + static_cast<double>(l.tree_nodes)));
  if (max_log <= 0.0) max_log = 1.0;
  std::string out =
      "<svg width=\"" + std::to_string(width) + "\" height=\"" + std::to_string(height) +
      "\" role=\"img\" aria-label=\"correspondence sets per level\" class=\"levels\">";
  out += "<line x1=\"" + std::to_string(left - 4) + "\" y1=\"" + std::to_string(top + plot) +
         "\" x2=\"" + std::to_string(width - 10) + "\" y2=\"" + std::to_string(top + plot) +
         "\" stroke=\"#888\"/>";
  int i = 0;
  for (const LevelStatistics& l : levels) {
    const long long nodes = l.tree_nodes, in_sets = l.pairs_in_sets;
    const long long correct = l.correct_pairs;
    const int level = l.level;
    const double h = plot * std::log10(1.0 + static_cast<double>(nodes)) / max_log;
    const double share =
        in_sets > 0 ? static_cast<double>(correct) / static_cast<double>(in_sets) : 0.0;
    const int x = left + i * (bar + gap);
    const bool electors = level >= elector_min_level;
    out += "<rect x=\"" + std::to_string(x) + "\" y=\"" + fixed(top + plot - h, 1) + "\" width=\"" +
           std::to_string(bar) + "\" height=\"" + fixed(h, 1) + "\" fill=\"" + ratio_colour(share) +
           "\"" + (electors ? " stroke=\"#111\" stroke-width=\"1.5\"" : "") + "><title>level " +
           std::to_string(level) + ": " + std::to_string(nodes) + " correspondence sets, " +
           std::to_string(correct) + "/" + std::to_string(in_sets) +
           " pairs correct</title></rect>";
    out += "<text x=\"" + std::to_string(x + bar / 2) + "\" y=\"" + fixed(top + plot - h - 4, 1) +
           "\" font-size=\"10\" text-anchor=\"middle\">" + std::to_string(nodes) + "</text>";
    out += "<text x=\"" + std::to_string(x + bar / 2) + "\" y=\"" +
           std::to_string(top + plot + 14) + "\" font-size=\"11\" text-anchor=\"middle\">L" +
           std::to_string(level) + "</text>";
    out += "<text x=\"" + std::to_string(x + bar / 2) + "\" y=\"" +
           std::to_string(top + plot + 28) +
           "\" font-size=\"10\" text-anchor=\"middle\" fill=\"#4a5262\">" +
           (in_sets > 0 ? fixed(100.0 * share, 0) + "%" : std::string("&ndash;")) + "</text>";
    ++i;
  }
  out += "</svg><p class=\"legend\" style=\"max-width:" + std::to_string(std::max(width, 260)) +
         "px\">Correspondence sets per search level (log scale, as in the paper's Tables 1 and 2); "
         "colour and % = "
         "share of their pairs that are correct; outlined bars: electors (L &#8805; " +
         std::to_string(elector_min_level) + ").</p>";
  return out;
}

std::string level_table(const std::vector<LevelStatistics>& levels) {
  std::string out = "<table><tr><th>level</th><th>candidates</th>";
  for (int t = 0; t < kPruningTestCount; ++t) {
    std::string test = pruning_test_name(static_cast<PruningTest>(t));
    test[0] = 'T';
    out += "<th>" + test + "</th>";
  }
  out +=
      "<th title=\"T4 skipped as degenerate\">T4 degen.</th><th>sets</th><th>pairs in sets</th>"
      "<th>correct</th><th>correct %</th></tr>";
  for (const LevelStatistics& l : levels) {
    const long long in_sets = l.pairs_in_sets, correct = l.correct_pairs;
    out += "<tr><td>" + std::to_string(l.level) + "</td>";
    std::vector<std::int64_t> cells = {l.candidates};
    cells.insert(cells.end(), l.rejected.begin(), l.rejected.end());
    for (const std::int64_t v : {l.t4_degenerate, l.tree_nodes, l.pairs_in_sets, l.correct_pairs}) {
      cells.push_back(v);
    }
    for (const std::int64_t v : cells) out += "<td>" + std::to_string(v) + "</td>";
    out +=
        "<td>" +
        (in_sets > 0 ? fixed(100.0 * static_cast<double>(correct) / static_cast<double>(in_sets), 1)
                     : std::string("&ndash;")) +
        "</td></tr>";
  }
  return out + "</table>";
}

std::string verdict_cell(const std::string& verdict) {
  if (verdict == "correct") return "<td class=\"l ok\">correct</td>";
  if (verdict == "wrong") return "<td class=\"l bad\">wrong</td>";
  return "<td class=\"l nj\">not judged</td>";
}

std::string method_table(const std::string& method, const PageMethod& answer,
                         const std::vector<Feature>& fa, const std::vector<Feature>& fb) {
  std::string out = "<div class=\"card\"><h3>" + html_escape(method_title(method)) + "</h3>";
  if (answer.counts) {
    const Counts c = counts_of(*answer.counts);
    out += "<p class=\"legend\">precision <b>" + ratio_text(c.precision) + "</b>, recall <b>" +
           ratio_text(c.recall) + "</b> (" + std::to_string(c.correct) + " correct of " +
           std::to_string(c.judged) + " judged, " + std::to_string(c.returned) + " returned, " +
           std::to_string(c.ground_truth) + " in ground truth)</p>";
  }
  const std::vector<MatchedPair>& pairs = answer.pairs;
  if (pairs.empty()) return out + "<p class=\"nj\">no pairs returned</p></div>";
  const bool support = pairs.front().support >= 0;
  const bool rated = std::any_of(pairs.begin(), pairs.end(),
                                 [](const MatchedPair& m) { return m.confidence.has_value(); });
  out += std::string("<table><tr><th>#</th><th class=\"l\">first model</th><th class=\"l\">second "
                     "model</th><th>") +
         (support ? "support" : "votes") + "</th>" + (rated ? "<th>confidence</th>" : "") +
         "<th class=\"l\">verdict</th></tr>";
  int k = 0;
  for (const MatchedPair& m : pairs) {
    const bool valid = m.p >= 0 && m.q >= 0 && m.p < static_cast<int>(fa.size()) &&
                       m.q < static_cast<int>(fb.size());
    out += "<tr><td>" + std::to_string(++k) + "</td><td class=\"l\">" +
           (valid ? html_escape(feature_name('p', m.p, fa[m.p])) : std::to_string(m.p)) +
           "</td><td class=\"l\">" +
           (valid ? html_escape(feature_name('q', m.q, fb[m.q])) : std::to_string(m.q)) +
           "</td><td>" + std::to_string(support ? m.support : m.votes) + "</td>" +
           (rated ? "<td>" + ratio_text(m.confidence) + "</td>" : std::string()) +
           verdict_cell(m.verdict) + "</tr>";
  }
  return out + "</table></div>";
}


// ---------------------------------------------------------------------------------------------
// 3D view (assets/viewer3d.js draws it with three.js)

// Coordinates for the page's JSON: 5 decimals are far below a pixel and keep pages light.
double rounded(double v) { return std::round(v * 1e5) / 1e5; }

json point_json(const Eigen::Vector3d& p) { return {rounded(p.x()), rounded(p.y()), rounded(p.z())}; }

// The parts of a model's 3D view that are the same on all its pages.
json model_shared_json(const Model& m) {
  json nodes = json::array(), edges = json::array();
  for (const Eigen::Vector3d& p : m.nodes) nodes.push_back(point_json(p));
  for (const auto& [i, j] : m.edges) edges.push_back({i, j});
  return {{"nodes", nodes}, {"edges", edges}, {"landmarks", m.landmarks}};
}

std::string base64(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (static_cast<std::uint8_t>(bytes[i]) << 16) |
                            (i + 1 < bytes.size() ? static_cast<std::uint8_t>(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < bytes.size() ? static_cast<std::uint8_t>(bytes[i + 2]) : 0);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

// Little-endian float32 / uint32 arrays, as the viewer's typed arrays read them.
template <class T, class Value>
void append_le(std::string& bytes, Value v) {
  const T x = static_cast<T>(v);
  unsigned char raw[sizeof(T)];
  std::memcpy(raw, &x, sizeof(T));
  static const bool big_endian = [] {
    const std::uint16_t one = 1;
    unsigned char first = 0;
    std::memcpy(&first, &one, 1);
    return first == 0;
  }();
  if (big_endian) std::reverse(raw, raw + sizeof(T));
  bytes.append(reinterpret_cast<const char*>(raw), sizeof(T));
}

}  // namespace

// assets/models/<id>.js: what the 3D view draws of one model on every page (the display proxy,
// the skeleton, the landmarks), a classic script since pages opened from disk may not fetch files.
std::string display_asset(const Model& m, const ReportMesh& mesh) {
  std::string vertices, triangles;
  for (const Eigen::Vector3d& p : mesh.vertices) {
    for (int k = 0; k < 3; ++k) append_le<float>(vertices, p[k]);
  }
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) append_le<std::uint32_t>(triangles, t[k]);
  }
  json entry = model_shared_json(m);
  entry["vertices"] = base64(vertices);
  entry["triangles"] = base64(triangles);
  return "window.EV3D_MESHES = window.EV3D_MESHES || {};\nwindow.EV3D_MESHES[" + json(m.id).dump() +
         "] = " + entry.dump() + ";\n";
}

namespace {

// The similarity x_A = s R x_B + t that best maps B's matched features onto A's (Umeyama);
// null with fewer than three pairs or a degenerate fit.
json fitted_alignment(const std::vector<Feature>& fa, const std::vector<Feature>& fb,
                      const std::vector<MatchedPair>& pairs) {
  std::vector<Eigen::Vector3d> pa, pb;
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.q < 0 || m.p >= static_cast<int>(fa.size()) || m.q >= static_cast<int>(fb.size()))
      continue;
    pa.push_back(fa[m.p].position);
    pb.push_back(fb[m.q].position);
  }
  if (pa.size() < 3) return nullptr;
  Eigen::Matrix3Xd A(3, pa.size()), B(3, pb.size());
  for (std::size_t k = 0; k < pa.size(); ++k) A.col(k) = pa[k], B.col(k) = pb[k];
  const Eigen::Matrix4d T = Eigen::umeyama(B, A, true);
  if (!T.allFinite()) return nullptr;
  const Eigen::Matrix3d sR = T.topLeftCorner<3, 3>();
  const double scale = std::cbrt(sR.determinant());
  if (!(scale > 0.0)) return nullptr;
  const Eigen::Matrix3d R = sR / scale;
  json rotation = json::array();
  for (int r = 0; r < 3; ++r) rotation.push_back({rounded(R(r, 0)), rounded(R(r, 1)), rounded(R(r, 2))});
  return {{"rotation", rotation},
          {"translation", point_json(T.topRightCorner<3, 1>())},
          {"scale", rounded(scale)}};
}

json model_3d(const Model& m, const std::vector<Feature>& features) {
  json feature_list = json::array();
  for (const Feature& f : features) {
    feature_list.push_back({{"position", point_json(f.position)}, {"kind", f.kind}, {"label", f.label}});
  }
  json out = {{"id", m.id},
              {"mesh", nullptr},
              {"mesh_ref", m.has_display ? json(m.id) : json(nullptr)},
              {"features", feature_list}};
  if (!m.has_display) out.update(model_shared_json(m));  // else in assets/models/<id>.js
  return out;
}

// The 3D view of a pair page: both display proxies, skeletons and the final answer's matches in
// the 2D view's colours; "align" applies the similarity fitted to those matches.
std::string view3d_section(const Model& a, const Model& b, const std::vector<Feature>& fa,
                           const std::vector<Feature>& fb, const std::vector<MatchedPair>& pairs) {
  json matches = json::array();
  int k = 0;
  for (const MatchedPair& m : pairs) {
    if (m.p < 0 || m.q < 0 || m.p >= static_cast<int>(fa.size()) || m.q >= static_cast<int>(fb.size()))
      continue;
    matches.push_back({{"p", m.p}, {"q", m.q}, {"color", match_colour(k++)},
                       {"verdict", m.verdict == "correct" || m.verdict == "wrong" ? m.verdict : "unjudged"}});
  }
  const json data = {{"models", {model_3d(a, fa), model_3d(b, fb)}},
                     {"matches", matches},
                     {"align", fitted_alignment(fa, fb, pairs)}};
  // "</" cannot close the script element early: JSON allows the escaped solidus.
  std::string text = data.dump();
  for (std::size_t at = text.find("</"); at != std::string::npos; at = text.find("</", at + 3)) {
    text.replace(at, 2, "<\\/");
  }
  return "<div class=\"ev3d\" data-src-id=\"ev3d-data\"></div><script type=\"application/json\" "
         "id=\"ev3d-data\">" + text + "</script><p class=\"legend\">The final answer in 3D: both "
         "display proxies (the surface the skeletoniser saw, decimated), skeletons and matched "
         "feature nodes in the colours of the 2D view; drag to orbit, scroll to zoom; <b>align</b> overlays "
         "the second model on the first by the similarity fitted to the matched nodes. Without "
         "WebGL, the 2D view below stands (and prints).</p>";
}

std::string view3d_scripts(const Model& a, const Model& b) {
  std::string out =
      "<script src=\"../assets/three/three.min.js\"></script>"
      "<script src=\"../assets/three/OrbitControls.js\"></script>";
  for (const Model* m : {&a, &b}) {
    if (m->has_display) out += "<script src=\"../assets/models/" + url_escape(m->id) + ".js\"></script>";
  }
  return out + "<script src=\"../assets/viewer3d.js\"></script>\n";
}

// The methods of a pair page in tab order: the final method first, then electors voting, then
// the others by name.
std::vector<std::string> page_methods(const PageMethods& answers, const std::string& final_method) {
  std::set<std::string> names;
  for (const auto& [method, answer] : answers) names.insert(method);
  std::vector<std::string> out;
  if (names.count(final_method)) out.push_back(final_method);
  for (const std::string& m : ordered_methods(names)) {
    if (m != final_method) out.push_back(m);
  }
  return out;
}

// Where the final answer differs from the pair's own electors-voting answer: which pairs it
// added and dropped, each with its verdict.
std::string changed_pairs(const std::string& final_method, const PageMethods& answers,
                          const std::vector<Feature>& fa, const std::vector<Feature>& fb) {
  const std::string own_method = name(Method::kElectorsVoting);
  if (final_method == own_method || !answers.count(final_method) || !answers.count(own_method)) {
    return "";
  }
  const std::vector<MatchedPair>& final_pairs = answers.at(final_method).pairs;
  const std::vector<MatchedPair>& own = answers.at(own_method).pairs;
  auto key_set = [](const std::vector<MatchedPair>& pairs) {
    std::set<std::pair<int, int>> keys;
    for (const MatchedPair& m : pairs) keys.insert({m.p, m.q});
    return keys;
  };
  const std::set<std::pair<int, int>> final_keys = key_set(final_pairs), own_keys = key_set(own);
  auto name = [&](const MatchedPair& m) {
    const bool valid = m.p >= 0 && m.q >= 0 && m.p < static_cast<int>(fa.size()) &&
                       m.q < static_cast<int>(fb.size());
    return valid ? html_escape(feature_name('p', m.p, fa[m.p]) + " \xe2\x86\x94 " +
                               feature_name('q', m.q, fb[m.q]))
                 : std::to_string(m.p) + " / " + std::to_string(m.q);
  };
  std::string rows;
  int right = 0, wrong = 0;
  for (const MatchedPair& m : final_pairs) {
    if (own_keys.count({m.p, m.q})) continue;
    rows += "<tr><td class=\"l\">added</td><td class=\"l\">" + name(m) + "</td>" +
            verdict_cell(m.verdict) + "</tr>";
    right += m.verdict == "correct", wrong += m.verdict == "wrong";
  }
  for (const MatchedPair& m : own) {
    if (final_keys.count({m.p, m.q})) continue;
    // Dropping a wrong pair is a right change, dropping a correct one a wrong change.
    rows += "<tr><td class=\"l\">dropped</td><td class=\"l\">" + name(m) + "</td>" +
            verdict_cell(m.verdict) + "</tr>";
    right += m.verdict == "wrong", wrong += m.verdict == "correct";
  }
  const std::string title = html_escape(method_title(final_method));
  if (rows.empty()) {
    return "<h2>Changes by " + title + "</h2><p class=\"legend\">The final answer is the pair's own "
           "electors-voting answer: no pair changed.</p>";
  }
  return "<h2>Changes by " + title + "</h2><p class=\"legend\">Pairs the final answer added to or "
         "dropped from the pair's own electors-voting answer, with their verdicts: " +
         std::to_string(right) + " right change(s) (a correct pair added or a wrong one dropped), " +
         std::to_string(wrong) + " wrong.</p><table><tr><th class=\"l\">change</th><th "
         "class=\"l\">pair</th><th class=\"l\">verdict</th></tr>" + rows + "</table>";
}

}  // namespace

std::string pair_page(const PairFile& pair, const CollectionEntry* collection, const Model& a,
                      const Model& b, const PairNav& nav, int elector_min_level,
                      const std::string& final_method, const ReportOptions& options) {
  const std::vector<Feature> fa = features_of(pair.a);
  const std::vector<Feature> fb = features_of(pair.b);
  const PageMethods answers = page_methods_of(pair, collection);
  const std::vector<std::string> methods = page_methods(answers, final_method);

  std::string extra;
  for (std::size_t i = 0; i < methods.size(); ++i) {
    extra += "#m" + std::to_string(i) + ":checked~svg .ov" + std::to_string(i) + "{display:inline}";
  }
  std::string out = page_head(a.id + " \xe2\x86\x94 " + b.id + " \xe2\x80\x94 evbatch", extra);
  out += "<nav><a href=\"../index.html\">&#8592; run summary</a>";
  if (!nav.previous.empty()) out += "<a href=\"" + nav.previous + "\">&#8249; previous pair</a>";
  if (!nav.next.empty()) out += "<a href=\"" + nav.next + "\">next pair &#8250;</a>";
  out += "</nav>";
  out += "<h1>" + html_escape(a.id) + " &#8596; " + html_escape(b.id) +
         "</h1><p class=\"sub\">classes " + html_escape(a.model_class) + " / " +
         html_escape(b.model_class) + "; " + std::to_string(fa.size()) + " and " +
         std::to_string(fb.size()) + " feature nodes; final answer: " +
         html_escape(method_title(methods.empty() ? final_method : methods.front())) + "</p>";

  out += "<div class=\"figs\">";
  for (const std::string& m : methods) {
    const PageMethod& answer = answers.at(m);
    if (answer.counts) {
      const Counts c = counts_of(*answer.counts);
      out += figure(ratio_text(c.precision) + " / " + ratio_text(c.recall),
                    html_escape(method_title(m)) + " P / R");
    }
  }
  out += figure(std::to_string(pair.electors), "electors");
  out += figure(std::to_string(pair.tree_nodes), "search tree nodes");
  out += figure(pair.truncated ? "yes" : "no",
                "search truncated" + (pair.truncated ? ": " + html_escape(pair.truncation_reason) : ""));
  if (!pair.scored) out += figure("no", "scored (ground truth on both)");
  out += "</div>";

  out += "<h2 id=\"view3d\">3D view</h2>" +
         view3d_section(a, b, fa, fb,
                        methods.empty() ? std::vector<MatchedPair>{} : answers.at(methods.front()).pairs);
  out += "<h2>Correspondence</h2>" + correspondence_figure(answers, a, b, fa, fb, methods);
  out += changed_pairs(final_method, answers, fa, fb);

  const auto own = answers.find(name(Method::kElectorsVoting));
  const std::vector<MatchedPair> chosen = own != answers.end() ? own->second.pairs : std::vector<MatchedPair>{};
  out += "<h2>Vote matrix</h2><div class=\"scroll\">" + vote_matrix(pair, fa, fb, chosen, options) +
         "</div>";

  out += "<h2>Electors per level</h2><div class=\"row\"><div>" +
         level_chart(pair.levels, elector_min_level) + "</div><div>" + level_table(pair.levels) +
         "</div></div>";

  out += "<h2>Answers per method</h2><div class=\"row\">";
  for (const std::string& m : methods) out += method_table(m, answers.at(m), fa, fb);
  out += "</div>";
  return out + view3d_scripts(a, b) + kPageTail;
}

}  // namespace evbatch::eval::report_detail
