#include "evbatch/eval/render_report.h"

#include <chrono>

#include "report_assets.h"
#include "report_common.h"
#include "report_heatmap.h"
#include "report_pair_page.h"

namespace evbatch::eval {
using namespace report_detail;

RunView::Display display_from_json(const json& display, const std::string& source) {
  const json& v = member(display, "vertices", source);
  const json& t = member(display, "triangles", source);
  if (!v.is_array() || !t.is_array() || v.size() % 3 != 0 || t.size() % 3 != 0) {
    throw std::runtime_error(source + ": vertices and triangles must be lists of triples");
  }
  RunView::Display out;
  for (std::size_t k = 0; k + 2 < v.size(); k += 3) {
    out.mesh.vertices.emplace_back(v[k].get<double>(), v[k + 1].get<double>(), v[k + 2].get<double>());
  }
  for (std::size_t k = 0; k + 2 < t.size(); k += 3) {
    out.mesh.triangles.push_back({t[k].get<int>(), t[k + 1].get<int>(), t[k + 2].get<int>()});
  }
  out.landmarks = display.value("landmarks", json::array());
  return out;
}

std::map<std::string, CollectionEntry> collection_pairs_of(CollectionFile collection) {
  std::map<std::string, CollectionEntry> out;
  for (CollectionEntry& e : collection.pairs) {
    const std::string key = e.a + "|" + e.b;
    out[key] = std::move(e);
  }
  return out;
}

void ReportOptions::validate() const {
  if (silhouette_resolution < 1 || heatmap_tile_models < 1 || heatmap_overview_cells < 1) {
    throw std::invalid_argument(
        "render_report: silhouette_resolution, heatmap_tile_models and "
        "heatmap_overview_cells must be positive");
  }
  if (vote_tooltip_cells < 0) throw std::invalid_argument("render_report: vote_tooltip_cells must be >= 0");
}

ReportPair report_pair_of(const std::string& file_name, const PairFile& pair,
                          const CollectionEntry* collection) {
  ReportPair out;
  out.file = file_name;
  out.a = pair.a.id;
  out.b = pair.b.id;
  out.scored = pair.scored;
  out.truncated = pair.truncated;
  out.electors = pair.electors;
  for (const auto& [method, result] : pair.methods) {
    if (result.counts) out.counts[name(method)] = *result.counts;
  }
  if (collection != nullptr && collection->counts) {
    out.counts[name(Method::kCollectionConsistency)] = *collection->counts;
  }
  return out;
}

ReportResult render_report(const RunView& view, const ReportMeshProvider& mesh_for_model,
                           const ReportOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  ReportResult result;
  const fs::path models_path = "models.json";
  const Summary& summary = view.summary;
  // The collection stage's answer per pair ("a|b"), shown as the method collection_consistency.
  const std::map<std::string, CollectionEntry>& collection_of = view.collection_pairs;
  const std::string final_method = name(summary.method);

  // Models, in display order: grouped by class (first appearance), run order within a class.
  std::vector<Model> models;
  std::map<std::string, int> model_index;
  for (const ModelRecord& m : view.models) {
    Model model;
    static_cast<ModelRecord&>(model) = m;
    if (model_index.count(model.id))
      throw std::runtime_error(models_path.string() + ": duplicate model id " + model.id);
    model_index[model.id] = static_cast<int>(models.size());
    models.push_back(std::move(model));
  }
  result.models = static_cast<int>(models.size());

  Heatmap heat;
  heat.method = final_method;
  {
    std::vector<std::string> class_order;
    for (const Model& m : models) {
      if (std::find(class_order.begin(), class_order.end(), m.model_class) == class_order.end()) {
        class_order.push_back(m.model_class);
      }
    }
    for (const std::string& c : class_order) {
      for (std::size_t i = 0; i < models.size(); ++i) {
        if (models[i].model_class == c) heat.order.push_back(static_cast<int>(i));
      }
    }
  }
  std::vector<int> position(models.size());
  for (std::size_t k = 0; k < heat.order.size(); ++k) {
    position[heat.order[k]] = static_cast<int>(k);
    heat.labels.push_back(models[heat.order[k]].id);
    heat.classes.push_back(models[heat.order[k]].model_class);
  }

  // Pairs, sorted by file name; the pair's models must be listed.
  std::vector<const ReportPair*> pairs;
  for (const ReportPair& p : view.pairs) pairs.push_back(&p);
  std::sort(pairs.begin(), pairs.end(),
            [](const ReportPair* x, const ReportPair* y) { return x->file < y->file; });
  const bool pair_pages = options.write_pair_pages && static_cast<bool>(view.load_pair);
  std::set<int> models_in_pairs;
  std::vector<std::pair<int, int>> pair_models(pairs.size(), {-1, -1});
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto ia = model_index.find(pairs[k]->a), ib = model_index.find(pairs[k]->b);
    if (ia == model_index.end() || ib == model_index.end()) {
      result.problems.push_back(pairs[k]->file + ": names no pair of listed models; skipped");
      continue;
    }
    pair_models[k] = {ia->second, ib->second};
    models_in_pairs.insert(ia->second);
    models_in_pairs.insert(ib->second);
  }

  // Skeletons, silhouettes and 3D display proxies of the models that have pair pages.
  std::vector<std::pair<std::string, std::string>> display_assets;
  if (pair_pages) {
    for (const int i : models_in_pairs) {
      Model& m = models[i];
      const fs::path skeleton_path = "skeletons/" + m.id + ".json";
      const auto found = view.skeletons.find(m.id);
      if (!m.ok || found == view.skeletons.end()) continue;
      const json& skeleton_file = found->second;
      const json& skeleton = member(skeleton_file, "skeleton", skeleton_path);
      for (const json& node : member(skeleton, "nodes", skeleton_path)) {
        m.nodes.push_back(vector3(member(node, "position", skeleton_path), skeleton_path));
      }
      for (const json& edge : member(skeleton, "edges", skeleton_path)) {
        const int a = edge.at(0).get<int>(), b = edge.at(1).get<int>();
        const int count = static_cast<int>(m.nodes.size());
        if (a < 0 || b < 0 || a >= count || b >= count) {
          throw std::runtime_error(skeleton_path.string() + ": edge " + edge.dump() +
                                   " names a missing node");
        }
        m.edges.emplace_back(a, b);
      }
      m.drawable = true;
      const auto display = view.displays.find(m.id);
      if (display != view.displays.end()) {
        m.landmarks = display->second.landmarks;
        if (!display->second.mesh.vertices.empty()) {
          m.has_display = true;
          display_assets.emplace_back("assets/models/" + m.id + ".js",
                                      display_asset(m, display->second.mesh));
        }
      }
      std::optional<ReportMesh> mesh;
      if (mesh_for_model) {
        try {
          mesh = mesh_for_model(m.id);
        } catch (const std::exception& e) {
          result.problems.push_back(m.id + ": mesh not drawn: " + e.what());
        }
      }
      const bool use_mesh = mesh && !mesh->vertices.empty();
      m.view = principal_view(use_mesh ? mesh->vertices : m.nodes);
      for (const Eigen::Vector3d& p : m.nodes) m.view.include(p);
      if (use_mesh) {
        m.silhouette = rasterize_silhouette(m.view, *mesh, options.silhouette_resolution);
        result.models_with_mesh += m.silhouette.path.empty() ? 0 : 1;
      }
    }
  }

  const Writer writer{&result};
  if (pair_pages) {
    for (const ReportAsset& asset : report_assets()) writer.write(asset.path, std::string(asset.bytes));
    for (auto& [path, bytes] : display_assets) writer.write(path, std::move(bytes));
  }
  int elector_min_level = 4;  // the paper's L* >= 4 when the summary does not record it
  if (summary.options.contains("matching") && summary.options["matching"].contains("search")) {
    elector_min_level = static_cast<int>(
        integer_or(summary.options["matching"]["search"], "elector_min_level", 4));
  }

  std::vector<std::size_t> valid_pairs;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (pair_models[k].first >= 0) valid_pairs.push_back(k);
  }
  const auto stem_of = [&](std::size_t k) { return fs::path(pairs[k]->file).stem().string(); };
  for (std::size_t v = 0; v < valid_pairs.size(); ++v) {
    const std::size_t k = valid_pairs[v];
    const ReportPair& pair = *pairs[k];
    const auto [ia, ib] = pair_models[k];
    Cell cell;
    cell.stem = stem_of(k);
    cell.scored = pair.scored;
    cell.truncated = pair.truncated;
    cell.electors = pair.electors;
    const auto counts = pair.counts.find(heat.method);
    if (counts != pair.counts.end()) cell.counts = counts->second;
    if (pair_pages && models[ia].drawable && models[ib].drawable) {
      const PairFile file = view.load_pair(pair.file);
      const auto found = collection_of.find(pair.a + "|" + pair.b);
      const CollectionEntry* collection = found != collection_of.end() ? &found->second : nullptr;
      PairNav nav;
      if (v > 0) nav.previous = url_escape(stem_of(valid_pairs[v - 1])) + ".html";
      if (v + 1 < valid_pairs.size()) nav.next = url_escape(stem_of(valid_pairs[v + 1])) + ".html";
      writer.write("pairs/" + cell.stem + ".html",
                   pair_page(file, collection, models[ia], models[ib], nav, elector_min_level,
                             final_method, options));
      cell.has_page = true;
      ++result.pair_pages;
    }
    ++result.pairs;
    const std::pair<int, int> key{std::min(position[ia], position[ib]),
                                  std::max(position[ia], position[ib])};
    if (!heat.cell_of.count(key)) {
      heat.cell_of[key] = static_cast<int>(heat.cells.size());
      heat.cells.push_back(std::move(cell));
    }
  }
  {
    for (const Summary::FailedPair& f : summary.failed_pairs) {
      const auto ia = model_index.find(f.a), ib = model_index.find(f.b);
      if (ia == model_index.end() || ib == model_index.end()) continue;
      const std::pair<int, int> key{std::min(position[ia->second], position[ib->second]),
                                    std::max(position[ia->second], position[ib->second])};
      if (heat.cell_of.count(key)) continue;
      Cell cell;
      cell.failed = true;
      cell.reason = f.reason;
      heat.cell_of[key] = static_cast<int>(heat.cells.size());
      heat.cells.push_back(std::move(cell));
    }
  }

  // Index page.
  const std::string& name = summary.name;
  std::string index = page_head(name + " \xe2\x80\x94 evbatch report");
  index += "<h1>" + html_escape(name) +
           "</h1><p class=\"sub\">evbatch run report: electors voting for shape "
           "correspondence (Au et al., EG 2010)</p>";
  index +=
      "<div class=\"figs\">" +
      figure(ratio_text(summary.counts.precision()) + " / " + ratio_text(summary.counts.recall()),
             std::string(title(summary.method)) + " P / R") +
      figure(ratio_text(summary.coverage.share()), "landmark coverage (labelled / landmarks)") +
      figure(std::to_string(summary.empty_pairs.size()), "empty pairs (>= 4 shared landmarks)") +
      figure(std::to_string(summary.models), "models") +
      figure(std::to_string(summary.failed_models.size()), "failed models") +
      figure(std::to_string(summary.pairs_matched) + " / " + std::to_string(summary.pairs),
             "pairs matched") +
      figure(std::to_string(summary.scored_pairs), "pairs scored") +
      figure(std::to_string(summary.failed_pairs.size()), "failed pairs") +
      figure(std::to_string(summary.electors), "electors (all pairs)") +
      figure(std::to_string(summary.truncated_pairs), "truncated searches") +
      "</div>";
  // Timings, thread count, cache hits and resumed pairs differ between runs of the same inputs;
  // they stay in summary.json so that this report is byte-identical across runs.
  index += "<p class=\"legend\">Timings, cache and resume figures: summary.json.</p>";

  index += "<h2>Methods</h2><table><tr><th class=\"l\">method</th><th>pairs</th>" +
           std::string(kCountsHeader) + "</tr>";
  std::set<std::string> method_names;
  for (const auto& [m, value] : summary.methods) method_names.insert(m);
  for (const std::string& m : ordered_methods(method_names)) {
    const MethodSummary& figures = summary.methods.at(m);
    const Counts c = counts_of(figures.pooled.counts, figures.pooled.pairs);
    index += "<tr><td class=\"l\">" + html_escape(method_title(m)) + "</td><td>" +
             std::to_string(c.pairs) + "</td>" + counts_row_cells(c) + "</tr>";
  }
  index +=
      "</table><p class=\"legend\">precision = correct / judged (pairs whose both nodes carry a "
      "landmark "
      "label), recall = correct / ground-truth pairs, strict precision = correct / returned.</p>";
  index += confidence_figure(summary.methods, ordered_methods(method_names));

  const auto& classes = summary.classes;
  if (!classes.empty()) {
    const std::vector<std::string> ms = ordered_methods(method_names);
    index += "<h2>Classes</h2><table><tr><th class=\"l\">classes</th><th>pairs</th>";
    for (const std::string& m : ms)
      index += "<th>" + html_escape(method_title(m)) + "<br>P / R</th>";
    index += "</tr>";
    for (const auto& [key, per_method] : classes) {
      long long pairs = 0;
      for (const auto& [m, value] : per_method) pairs = std::max(pairs, static_cast<long long>(value.pairs));
      std::string label = key;
      const auto bar = label.find('|');
      if (bar != std::string::npos)
        label = label.substr(0, bar) + " \xc3\x97 " + label.substr(bar + 1);
      index += "<tr><td class=\"l\">" + html_escape(label) + "</td><td>" + std::to_string(pairs) +
               "</td>";
      for (const std::string& m : ms) {
        const auto found = per_method.find(m);
        if (found == per_method.end()) {
          index += "<td>&ndash;</td>";
          continue;
        }
        const Counts c = counts_of(found->second.counts, found->second.pairs);
        index += "<td>" + ratio_text(c.precision) + " / " + ratio_text(c.recall) + "</td>";
      }
      index += "</tr>";
    }
    index += "</table>";
  }

  const std::vector<Summary::FailedModel>& failed_models = summary.failed_models;
  const std::vector<Summary::FailedPair>& failed_pairs = summary.failed_pairs;
  if (!failed_models.empty() || !failed_pairs.empty()) {
    index += "<h2>Failures</h2>";
    if (!failed_models.empty()) {
      index +=
          "<table class=\"failed\"><tr><th class=\"l\">model</th><th class=\"l\">stage</th><th "
          "class=\"l\">reason"
          "</th></tr>";
      for (const Summary::FailedModel& f : failed_models) {
        index += "<tr><td class=\"l bad\">" + html_escape(f.id) + "</td><td class=\"l\">" +
                 html_escape(f.stage) + "</td><td class=\"l\" style=\"white-space:normal\">" +
                 html_escape(f.reason) + "</td></tr>";
      }
      index += "</table>";
    }
    if (!failed_pairs.empty()) {
      index +=
          "<h3>Failed pairs</h3><table><tr><th class=\"l\">pair</th><th "
          "class=\"l\">reason</th></tr>";
      for (const Summary::FailedPair& f : failed_pairs) {
        index += "<tr><td class=\"l\">" + html_escape(f.a + " \xc3\x97 " + f.b) +
                 "</td><td class=\"l\">" + html_escape(f.reason) + "</td></tr>";
      }
      index += "</table>";
    }
  }

  index += "<h2>Pairs</h2>" + heatmap_legend(heat.method);
  const int n = static_cast<int>(heat.order.size());
  const std::string pair_prefix = "pairs/";
  if (n <= options.heatmap_tile_models) {
    index += "<div class=\"scroll\">" + heatmap_svg(heat, 0, n, 0, n, pair_prefix) + "</div>";
  } else {
    const int block = (n + options.heatmap_overview_cells - 1) / options.heatmap_overview_cells;
    const int tile = (options.heatmap_tile_models + block - 1) / block * block;
    const int tiles = (n + tile - 1) / tile;
    std::set<std::pair<int, int>> written;
    for (int tr = 0; tr < tiles; ++tr) {
      for (int tc = 0; tc < tiles; ++tc) {
        const int r0 = tr * tile, r1 = std::min(n, r0 + tile), c0 = tc * tile,
                  c1 = std::min(n, c0 + tile);
        bool any = false;
        for (auto it = heat.cell_of.begin(); it != heat.cell_of.end() && !any; ++it) {
          const auto [lo, hi] = it->first;
          any = (lo >= r0 && lo < r1 && hi >= c0 && hi < c1) ||
                (hi >= r0 && hi < r1 && lo >= c0 && lo < c1);
        }
        if (!any) continue;
        written.insert({tr, tc});
        std::string page = page_head(name + " pairs " + heat.labels[r0] +
                                     " \xe2\x80\xa6 \xc3\x97 " + heat.labels[c0] + " \xe2\x80\xa6");
        page += "<nav><a href=\"../index.html\">&#8592; run summary</a></nav><h1>Pairs: rows " +
                html_escape(heat.labels[r0]) + " &#8230; " + html_escape(heat.labels[r1 - 1]) +
                ", columns " + html_escape(heat.labels[c0]) + " &#8230; " +
                html_escape(heat.labels[c1 - 1]) + "</h1>" + heatmap_legend(heat.method) +
                "<div class=\"scroll\">" + heatmap_svg(heat, r0, r1, c0, c1, "../pairs/") +
                "</div>" + kPageTail;
        writer.write("heatmap/tile_" + std::to_string(tr) + "_" + std::to_string(tc) + ".html", page);
        ++result.tile_pages;
      }
    }
    index += "<p class=\"legend\">" + std::to_string(n) + " models: each square pools " +
             std::to_string(block) + "&times;" + std::to_string(block) +
             " model pairs; click a framed tile (" + std::to_string(tile) +
             " models per side) for its pairs.</p>" + overview_svg(heat, block, tile, written);
  }

  index +=
      "<h2>Models</h2><table><tr><th class=\"l\">model</th><th "
      "class=\"l\">class</th><th>features</th>"
      "<th>junctions</th><th>labelled</th><th>raw skeleton nodes</th><th "
      "class=\"l\">status</th></tr>";
  for (const int i : heat.order) {
    const Model& m = models[i];
    // A failed model has no figures.
    auto count = [&](int v) { return m.ok ? std::to_string(v) : std::string("&ndash;"); };
    index += "<tr><td class=\"l\">" + html_escape(m.id) + "</td><td class=\"l\">" +
             html_escape(m.model_class) + "</td><td>" + count(m.features) + "</td><td>" +
             count(m.junctions) + "</td><td>" +
             (m.ok && m.ground_truth ? count(m.labelled_features) : std::string("no landmarks")) +
             "</td><td>" + count(m.raw_skeleton_nodes) + "</td><td class=\"l " +
             (m.ok ? "ok\">ok" : "bad\">failed: " + html_escape(m.stage)) + "</td></tr>";
  }
  index += "</table>";
  if (!result.problems.empty()) {
    index += "<h2>Report problems</h2><ul>";
    for (const std::string& p : result.problems) index += "<li>" + html_escape(p) + "</li>";
    index += "</ul>";
  }
  index += std::string("<p class=\"legend\">Generated by evbatch from ") +
           "summary.json, models.json, pairs/ and "
           "skeletons/ in this folder.</p>" +
           kPageTail;
  writer.write("index.html", index);
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch::eval
