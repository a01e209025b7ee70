#include "report_svg.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "evbatch/eval/text_format.h"

namespace evbatch::eval::report_detail {
namespace {

struct Rgb {
  double r, g, b;
};

std::string hex(const Rgb& c) {
  auto byte = [](double v) { return static_cast<int>(std::lround(std::clamp(v, 0.0, 255.0))); };
  char buffer[8];
  std::snprintf(buffer, sizeof buffer, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buffer;
}

Rgb interpolate(const std::vector<Rgb>& stops, double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0);
  const double x = t * static_cast<double>(stops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), stops.size() - 2);
  const double f = x - static_cast<double>(i);
  return {stops[i].r + f * (stops[i + 1].r - stops[i].r),
          stops[i].g + f * (stops[i + 1].g - stops[i].g),
          stops[i].b + f * (stops[i + 1].b - stops[i].b)};
}

const std::vector<Rgb>& viridis() {
  static const std::vector<Rgb> stops = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  return stops;
}

}  // namespace

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string url_escape(const std::string& text) {
  static const char* digits = "0123456789ABCDEF";
  std::string out;
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (std::isalnum(u) != 0 || c == '.' || c == '_' || c == '~' || c == '-') {
      out += c;
    } else {
      out += '%';
      out += digits[u >> 4];
      out += digits[u & 15];
    }
  }
  return out;
}

std::string fixed(double value, int decimals) { return format_fixed(value, decimals); }

std::string ratio_colour(double ratio) { return hex(interpolate(viridis(), ratio)); }

std::string ratio_text_colour(double ratio) { return ratio > 0.55 ? "#111" : "#fff"; }

std::string vote_colour(double fraction) {
  static const std::vector<Rgb> stops = {
      {247, 251, 255}, {158, 202, 225}, {33, 113, 181}, {8, 48, 107}};
  return hex(interpolate(stops, fraction));
}

std::string match_colour(int k) {
  static const std::array<const char*, 12> palette = {"#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd",
                                                      "#8c564b", "#e377c2", "#17becf", "#bcbd22",
                                                      "#393b79", "#ad494a", "#637939", "#7b4173"};
  return palette[static_cast<std::size_t>(k) % palette.size()];
}

void ModelView::include(const Eigen::Vector3d& p) {
  const Eigen::Vector2d q = project(p);
  u_min = std::min(u_min, q.x());
  u_max = std::max(u_max, q.x());
  v_min = std::min(v_min, q.y());
  v_max = std::max(v_max, q.y());
}

ModelView principal_view(const std::vector<Eigen::Vector3d>& points) {
  ModelView view;
  if (points.empty()) return view;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  view.centre = mean;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const Eigen::Vector3d& p : points) covariance += (p - mean) * (p - mean).transpose();
  if (points.size() >= 3 && covariance.norm() > 0.0) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
    if (solver.info() == Eigen::Success &&
        solver.eigenvalues()(1) > 1e-12 * solver.eigenvalues()(2)) {
      view.horizontal = solver.eigenvectors().col(2).normalized();
      view.vertical = solver.eigenvectors().col(1).normalized();
    }
  }
  double skew_u = 0.0, skew_v = 0.0;
  for (const Eigen::Vector3d& p : points) {
    const double u = (p - mean).dot(view.horizontal), v = (p - mean).dot(view.vertical);
    skew_u += u * u * u;
    skew_v += v * v * v;
  }
  if (skew_u < 0.0) view.horizontal = -view.horizontal;
  if (skew_v > 0.0) view.vertical = -view.vertical;
  const Eigen::Vector2d first = view.project(points.front());
  view.u_min = view.u_max = first.x();
  view.v_min = view.v_max = first.y();
  for (const Eigen::Vector3d& p : points) view.include(p);
  return view;
}

Silhouette rasterize_silhouette(const ModelView& view, const ReportMesh& mesh, int resolution) {
  Silhouette out;
  const double extent = std::max(view.u_max - view.u_min, view.v_max - view.v_min);
  if (mesh.triangles.empty() || !(extent > 0.0) || resolution < 1) return out;
  out.cell = extent / resolution;
  const int cols = static_cast<int>(std::ceil((view.u_max - view.u_min) / out.cell)) + 1;
  const int rows = static_cast<int>(std::ceil((view.v_max - view.v_min) / out.cell)) + 1;
  std::vector<std::uint8_t> grid(static_cast<std::size_t>(cols) * rows, 0);
  std::vector<Eigen::Vector2d> g(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Eigen::Vector2d q = view.project(mesh.vertices[i]);
    g[i] = {(q.x() - view.u_min) / out.cell, (view.v_max - q.y()) / out.cell};
  }
  auto mark = [&](int x, int y) {
    if (x >= 0 && y >= 0 && x < cols && y < rows) grid[static_cast<std::size_t>(y) * cols + x] = 1;
  };
  const auto n = static_cast<int>(mesh.vertices.size());
  for (const std::array<int, 3>& t : mesh.triangles) {
    if (t[0] < 0 || t[1] < 0 || t[2] < 0 || t[0] >= n || t[1] >= n || t[2] >= n) continue;
    const Eigen::Vector2d a = g[t[0]], b = g[t[1]], c = g[t[2]];
    // Thin slivers cover no cell centre: their corners still mark their cells.
    for (const Eigen::Vector2d& p : {a, b, c})
      mark(static_cast<int>(p.x()), static_cast<int>(p.y()));
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (area == 0.0) continue;
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 =
        std::min(cols - 1, static_cast<int>(std::floor(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 =
        std::min(rows - 1, static_cast<int>(std::floor(std::max({a.y(), b.y(), c.y()}))));
    const double sign = area > 0.0 ? 1.0 : -1.0;
    auto edge = [sign](const Eigen::Vector2d& p, const Eigen::Vector2d& q, double x, double y) {
      return sign * ((q.x() - p.x()) * (y - p.y()) - (q.y() - p.y()) * (x - p.x()));
    };
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const double cx = x + 0.5, cy = y + 0.5;
        if (edge(a, b, cx, cy) >= 0.0 && edge(b, c, cx, cy) >= 0.0 && edge(c, a, cx, cy) >= 0.0)
          mark(x, y);
      }
    }
  }
  for (int y = 0; y < rows; ++y) {
    for (int x = 0; x < cols;) {
      if (!grid[static_cast<std::size_t>(y) * cols + x]) {
        ++x;
        continue;
      }
      int end = x;
      while (end < cols && grid[static_cast<std::size_t>(y) * cols + end]) ++end;
      out.filled_cells += end - x;
      out.path += "M" + std::to_string(x) + " " + std::to_string(y) + "h" +
                  std::to_string(end - x) + "v1h-" + std::to_string(end - x) + "z";
      x = end;
    }
  }
  return out;
}

}  // namespace evbatch::eval::report_detail
