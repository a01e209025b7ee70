#include "report_heatmap.h"

#include <array>
#include <tuple>

namespace evbatch::eval::report_detail {
namespace {

// ---------------------------------------------------------------------------------------------
// Heatmap


struct CellLook {
  std::string fill, title;
  bool link = false;
  std::optional<double> value;  // the ratio shown, when defined
};

CellLook look(const Heatmap& h, int row, int col) {
  CellLook out;
  if (row == col) {
    out.fill = "#eceef1";
    return out;
  }
  const auto it = h.cell_of.find({std::min(row, col), std::max(row, col)});
  if (it == h.cell_of.end()) return out;  // pair not in this run
  const Cell& c = h.cells[it->second];
  const std::string names = h.labels[row] + " \xc3\x97 " + h.labels[col];
  out.link = c.has_page;
  if (c.failed) {
    out.fill = "#3b3f46";
    out.title = names + ": failed: " + c.reason;
    return out;
  }
  if (!c.scored) {
    out.fill = "#c3c8cf";
    out.title = names + ": not scored (no ground truth)";
    return out;
  }
  const Counts counts = c.counts ? counts_of(*c.counts) : Counts{};
  const bool precision = row < col;
  const std::optional<double> value = precision ? counts.precision : counts.recall;
  const std::string what = precision ? "precision" : "recall";
  if (!value) {
    out.fill = "#e3e6ea";
    out.title = names + ": " + what + " undefined (" +
                std::to_string(precision ? counts.judged : counts.ground_truth) + " " +
                (precision ? "judged" : "in ground truth") + ")";
    return out;
  }
  out.fill = ratio_colour(*value);
  out.value = value;
  out.title = names + ": " + what + " " + fixed(*value, 3) + " (" + std::to_string(counts.correct) +
              "/" + std::to_string(precision ? counts.judged : counts.ground_truth) + ")";
  return out;
}

}  // namespace

// Full-resolution heatmap over display rows [r0, r1) x columns [c0, c1), one link per cell.
std::string heatmap_svg(const Heatmap& h, int r0, int r1, int c0, int c1,
                        const std::string& pair_href_prefix) {
  const int rows = r1 - r0, cols = c1 - c0;
  const int cell = std::clamp(720 / std::max(rows, cols), 9, 34);
  std::size_t longest = 4;
  for (int i = r0; i < r1; ++i) longest = std::max(longest, h.labels[i].size());
  for (int j = c0; j < c1; ++j) longest = std::max(longest, h.labels[j].size());
  longest = std::min<std::size_t>(longest, 24);
  const int font = std::min(12, cell - 1);
  const int margin = static_cast<int>(longest) * font * 6 / 10 + 12;
  const int left = margin, top = margin;
  const int width = left + cols * cell + 12, height = top + rows * cell + 12;
  auto clip = [](const std::string& s) {
    return s.size() > 24 ? s.substr(0, 23) + "\xe2\x80\xa6" : s;
  };
  std::string out = "<svg class=\"heatmap\" width=\"" + std::to_string(width) + "\" height=\"" +
                    std::to_string(height) + "\" role=\"img\" aria-label=\"pair heatmap\">";
  for (int i = r0; i < r1; ++i) {
    out += "<text x=\"" + std::to_string(left - 4) + "\" y=\"" +
           fixed(top + (i - r0 + 0.75) * cell, 1) + "\" font-size=\"" + std::to_string(font) +
           "\" text-anchor=\"end\">" + html_escape(clip(h.labels[i])) + "</text>";
  }
  for (int j = c0; j < c1; ++j) {
    out += "<text transform=\"translate(" + fixed(left + (j - c0 + 0.75) * cell, 1) + " " +
           std::to_string(top - 4) + ") rotate(-60)\" font-size=\"" + std::to_string(font) + "\">" +
           html_escape(clip(h.labels[j])) + "</text>";
  }
  out += "<g stroke=\"#fff\" stroke-width=\"1\">";
  for (int i = r0; i < r1; ++i) {
    for (int j = c0; j < c1; ++j) {
      const CellLook l = look(h, i, j);
      if (l.fill.empty()) continue;
      const std::string rect = "<rect x=\"" + std::to_string(left + (j - c0) * cell) + "\" y=\"" +
                               std::to_string(top + (i - r0) * cell) + "\" width=\"" +
                               std::to_string(cell) + "\" height=\"" + std::to_string(cell) +
                               "\" fill=\"" + l.fill + "\"";
      std::string body = l.title.empty()
                             ? rect + "/>"
                             : rect + "><title>" + html_escape(l.title) + "</title></rect>";
      if (cell >= 30 && l.value) {
        body += "<text x=\"" + fixed(left + (j - c0 + 0.5) * cell, 1) + "\" y=\"" +
                fixed(top + (i - r0 + 0.62) * cell, 1) +
                "\" font-size=\"10\" text-anchor=\"middle\" stroke=\"none\" "
                "pointer-events=\"none\" fill=\"" +
                ratio_text_colour(*l.value) + "\">" + fixed(*l.value, 2) + "</text>";
      }
      if (l.link) {
        const Cell& c = h.cells[h.cell_of.at({std::min(i, j), std::max(i, j)})];
        out += "<a href=\"" + pair_href_prefix + url_escape(c.stem) + ".html\">" + body + "</a>";
      } else {
        out += body;
      }
    }
  }
  out += "</g>";
  // Class boundaries.
  for (int i = std::max(r0, 1); i < r1; ++i) {
    if (h.classes[i] != h.classes[i - 1]) {
      out += "<line x1=\"" + std::to_string(left) + "\" x2=\"" +
             std::to_string(left + cols * cell) + "\" y1=\"" +
             std::to_string(top + (i - r0) * cell) + "\" y2=\"" +
             std::to_string(top + (i - r0) * cell) + "\" stroke=\"#1d2330\" stroke-width=\"1.5\"/>";
    }
  }
  for (int j = std::max(c0, 1); j < c1; ++j) {
    if (h.classes[j] != h.classes[j - 1]) {
      out += "<line y1=\"" + std::to_string(top) + "\" y2=\"" + std::to_string(top + rows * cell) +
             "\" x1=\"" + std::to_string(left + (j - c0) * cell) + "\" x2=\"" +
             std::to_string(left + (j - c0) * cell) +
             "\" stroke=\"#1d2330\" stroke-width=\"1.5\"/>";
    }
  }
  return out + "</svg>";
}

// Pooled overview for large runs: blocks of `block` models, colours quantised into shared paths,
// one link per tile of `tile` models (a multiple of block).
std::string overview_svg(const Heatmap& h, int block, int tile,
                         const std::set<std::pair<int, int>>& tiles_written) {
  const int n = static_cast<int>(h.order.size());
  const int g = (n + block - 1) / block;
  const int cell = std::clamp(720 / g, 3, 12);
  const int left = 10, top = 10;
  constexpr int kBins = 32;
  std::vector<std::array<long long, 2>> pooled(static_cast<std::size_t>(g) * g, {0, 0});
  std::vector<char> any(static_cast<std::size_t>(g) * g, 0);
  for (const auto& [key, index] : h.cell_of) {
    const Cell& c = h.cells[index];
    const int bi = key.first / block, bj = key.second / block;
    for (const auto& [r, col, precision] : {std::tuple{bi, bj, true}, std::tuple{bj, bi, false}}) {
      auto& slot = pooled[static_cast<std::size_t>(r) * g + col];
      any[static_cast<std::size_t>(r) * g + col] = 1;
      if (c.failed || !c.scored || !c.counts) continue;
      slot[0] += c.counts->correct;
      slot[1] += precision ? c.counts->judged : c.counts->ground_truth;
    }
  }
  std::map<int, std::string> paths;  // bin (-1: no judged pairs) -> path data
  for (int r = 0; r < g; ++r) {
    for (int col = 0; col < g; ++col) {
      const std::size_t k = static_cast<std::size_t>(r) * g + col;
      if (!any[k]) continue;
      const int bin =
          pooled[k][1] > 0
              ? static_cast<int>(std::lround(static_cast<double>(pooled[k][0]) /
                                             static_cast<double>(pooled[k][1]) * (kBins - 1)))
              : -1;
      paths[bin] += "M" + std::to_string(left + col * cell) + " " + std::to_string(top + r * cell) +
                    "h" + std::to_string(cell) + "v" + std::to_string(cell) + "h-" +
                    std::to_string(cell) + "z";
    }
  }
  const int size = g * cell;
  std::string out = "<svg class=\"overview\" width=\"" + std::to_string(left + size + 10) +
                    "\" height=\"" + std::to_string(top + size + 10) +
                    "\" role=\"img\" aria-label=\"pair heatmap overview\">";
  out += "<rect x=\"" + std::to_string(left) + "\" y=\"" + std::to_string(top) + "\" width=\"" +
         std::to_string(size) + "\" height=\"" + std::to_string(size) +
         "\" fill=\"#fff\" stroke=\"#ccc\"/>";
  for (const auto& [bin, d] : paths) {
    out +=
        "<path shape-rendering=\"crispEdges\" fill=\"" +
        (bin < 0 ? std::string("#e3e6ea") : ratio_colour(static_cast<double>(bin) / (kBins - 1))) +
        "\" d=\"" + d + "\"/>";
  }
  const int tile_cells = tile / block;
  for (const auto& [tr, tc] : tiles_written) {
    const int r0 = tr * tile, c0 = tc * tile;
    const int r1 = std::min(n, r0 + tile), c1 = std::min(n, c0 + tile);
    out +=
        "<a href=\"heatmap/tile_" + std::to_string(tr) + "_" + std::to_string(tc) +
        ".html\"><rect x=\"" + std::to_string(left + tc * tile_cells * cell) + "\" y=\"" +
        std::to_string(top + tr * tile_cells * cell) + "\" width=\"" +
        std::to_string(tile_cells * cell) + "\" height=\"" + std::to_string(tile_cells * cell) +
        "\" fill=\"#000\" fill-opacity=\"0\" stroke=\"#1d2330\" stroke-opacity=\"0.25\"><title>" +
        html_escape(h.labels[r0] + " \xe2\x80\xa6 " + h.labels[r1 - 1] + " \xc3\x97 " +
                    h.labels[c0] + " \xe2\x80\xa6 " + h.labels[c1 - 1]) +
        "</title></rect></a>";
  }
  return out + "</svg>";
}

std::string heatmap_legend(const std::string& method) {
  return "<div class=\"legend\" "
         "style=\"display:flex;gap:12px;align-items:center;flex-wrap:wrap\">" +
         ratio_legend() +
         "<span>Upper triangle: <b>precision</b> (row model first), lower triangle: <b>recall</b> "
         "of " + html_escape(method_title(method)) + "; "
         "<span class=\"sw\" style=\"background:#e3e6ea\"></span>undefined"
         "<span class=\"sw\" style=\"background:#c3c8cf\"></span>not scored"
         "<span class=\"sw\" style=\"background:#3b3f46\"></span>failed"
         "<span class=\"sw\" style=\"background:#fff\"></span>not in this run. Click a cell for "
         "the pair.</span></div>";
}

}  // namespace evbatch::eval::report_detail
