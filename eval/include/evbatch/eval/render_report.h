#pragma once
// The HTML report of a run, rendered from the run's results in memory (a RunView) to a set of
// files, path -> bytes, as eval/tables.h renders tables to strings; the pipeline writes them.
// report/index.html: run figures headed by the final method, per-method and per-class scores,
// failed models, a precision/recall heatmap of the final method over all model pairs (tile pages
// for large runs). report/pairs/<A>__<B>.html, one per pair: the final answer first and one tab
// per method (skeletons over mesh silhouettes, each returned pair with its votes or support and
// confidence), the pairs the collection stage changed, the vote matrix, electors per level, and a
// 3D view (three.js, vendored under report/assets/ with its licence) of both display proxies,
// skeletons and matches with orbit controls and an "align" button. No network; opens from disk.
// Same view, same bytes.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "evbatch/eval/run_files.h"

namespace evbatch::eval {

// A model's surface, only used to draw its silhouette behind the skeleton.
struct ReportMesh {
  std::vector<Eigen::Vector3d> vertices;      // model coordinates (the skeleton's frame)
  std::vector<std::array<int, 3>> triangles;  // 0-based indices into vertices
};

// Returns the mesh of a model id, or std::nullopt to draw the skeleton alone. May throw; the
// report then draws that model without a silhouette and lists the message on the index page.
using ReportMeshProvider = std::function<std::optional<ReportMesh>(const std::string& model_id)>;

// What the report shows: the contents of the run's files, as the pipeline holds them.
// One matched pair of the run as the index shows it (its heatmap cell).
struct ReportPair {
  std::string file;  // "pairs/<A>__<B>.json": its page is made from this file
  std::string a, b;  // model ids
  bool scored = false;
  bool truncated = false;
  std::int64_t electors = 0;
  std::map<std::string, MatchCounts> counts;  // by method name (scored pairs), the collection stage's too
};

// A pair's ReportPair from its file and the collection stage's answer for it (or null).
[[nodiscard]] ReportPair report_pair_of(const std::string& file_name, const PairFile& pair,
                                        const CollectionEntry* collection);

struct RunView {
  Summary summary;                  // summary.json
  std::vector<ModelRecord> models;  // models.json
  // collection.json's entry per pair, by "<a>|<b>" (model ids); empty when the collection stage
  // did not run. collection_pairs_of() makes it from a whole collection.json.
  std::map<std::string, CollectionEntry> collection_pairs;
  // skeletons/<id>.json per model id (models that have pair pages need theirs).
  std::map<std::string, nlohmann::json> skeletons;
  // The 3D view's data per model id (skeletons/<id>.display.json): the display proxy and the
  // landmarks ([{"name", "position": [x, y, z]}]); a model without one is drawn as its skeleton.
  struct Display {
    ReportMesh mesh;
    nlohmann::json landmarks = nlohmann::json::array();
  };

  std::map<std::string, Display> displays;
  // The run's matched pairs, in any order.
  std::vector<ReportPair> pairs;
  // How to read a pair file (it may throw; the error names it), for the pair pages; empty when
  // the run wrote no pair files (no pair pages then).
  std::function<PairFile(const std::string& pair_file)> load_pair;
};

// collection.json's pairs as RunView::collection_pairs wants them.
[[nodiscard]] std::map<std::string, CollectionEntry> collection_pairs_of(CollectionFile collection);

// The 3D view's data of one model from its skeletons/<id>.display.json content ({"vertices":
// [x, y, z, ...], "triangles": [i, j, k, ...], "landmarks": [...]}); throws std::runtime_error
// naming `source` when the lists are not triples.
[[nodiscard]] RunView::Display display_from_json(const nlohmann::json& display,
                                                 const std::string& source);

struct ReportOptions {
  // Rows (and columns) of the silhouette raster along a model's largest principal axis; the
  // silhouette is stored as run-length rectangles, so its size grows with this, not with the mesh.
  int silhouette_resolution = 240;
  // Up to this many models the index shows the full pair heatmap with one link per cell; above,
  // it shows an overview (pooled blocks) linking to tile pages of this many models per side.
  int heatmap_tile_models = 40;
  // Overview heatmap cells per side at most (each pools ceil(models / this) models per side).
  int heatmap_overview_cells = 100;
  // Write report/pairs/<A>__<B>.html for every pair file (off: index pages only).
  bool write_pair_pages = true;
  // Vote matrices larger than this many cells are drawn without per-cell tooltips.
  int vote_tooltip_cells = 2500;

  // Throws std::invalid_argument ("render_report: ...") unless the resolution, tile and
  // overview sizes are positive and the tooltip limit is >= 0.
  void validate() const;
};

struct ReportResult {
  std::map<std::string, std::string> files;  // path under report/ ('/'-separated) -> bytes
  int models = 0;                     // models listed in models.json
  int models_with_mesh = 0;           // models drawn with a silhouette
  int pairs = 0;                      // pair files read
  int pair_pages = 0;                 // pair pages written
  int tile_pages = 0;                 // heatmap tile pages written (0 when the index holds it all)
  std::vector<std::string> problems;  // non-fatal: unreadable meshes, pair files of unknown models
  long long bytes = 0;                // all report files together
  std::size_t largest_page_bytes = 0;
  long long assets_bytes = 0;         // report/assets/ (three.js, the viewer, display proxies)
  double seconds = 0.0;               // wall time of the rendering
};

// Renders the report. Throws std::runtime_error naming the file and the problem when models.json
// or a pair or skeleton file of a listed model is malformed. `mesh_for_model` may be empty (no
// silhouettes).
[[nodiscard]] ReportResult render_report(const RunView& view, const ReportMeshProvider& mesh_for_model,
                                         const ReportOptions& options = {});

}  // namespace evbatch::eval
