// Makes one deterministic variant of a mesh for the robustness benchmark (docs/robustness.md,
// driven by scripts/robustness): the same shape as a different mesher,
// scanner or modeller might have made it.
//
//   evbatch_mesh_variant --variant NAME --seed S --in MESH --out OUT.off
//       [--landmarks IN.json --landmarks-out OUT.json]
//
// Variants (parameters in docs/robustness.md):
//   subdivided      one step of Loop subdivision (about 4x the vertices)
//   decimated       LindstromTurk edge collapse down to about 1,500 vertices
//   holes           5-20 small holes (1- or 2-ring patches around seeded, spaced-apart vertices)
//   anisotropic     isotropic remeshing of the mesh stretched 4x along a seeded axis, then
//                   unstretched: long thin triangles, about the input's vertex count
//   split_part      the head cut off into its own component, overlapping the body in a band
//   noise           every vertex moved by up to 0.2% of the bounding-box diagonal
//   rotated_scaled  a seeded rotation and a seeded uniform scale in [0.1, 10] about the origin
//
// The same input, variant and seed give the same output bytes: std::mt19937_64 seeded through
// std::seed_seq (both specified exactly by the C++ standard), real numbers made here from its
// integers, CGAL on Surface_mesh (index-ordered), OFF written with %.9g.
// Landmarks follow by position: the output file has every landmark of the input, "point"s mapped
// by the variant's map (rotated_scaled; the identity otherwise), "vertex" landmarks replaced by
// the input vertex's (mapped) position; every other field is kept, "mesh" names OUT.
// Exit status: 0 done, 2 bad command line or input (the message names the file and the problem),
// 1 for other errors.

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/border.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/Count_stop_predicate.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_cost.h>
#include <CGAL/Surface_mesh_simplification/Policies/Edge_collapse/LindstromTurk_placement.h>
#include <CGAL/Surface_mesh_simplification/edge_collapse.h>
#include <CGAL/boost/graph/selection.h>
#include <CGAL/subdivision_method_3.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "evbatch/mesh/read_mesh.h"

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using VertexIndex = Mesh::Vertex_index;
using FaceIndex = Mesh::Face_index;
namespace PMP = CGAL::Polygon_mesh_processing;
namespace SMS = CGAL::Surface_mesh_simplification;
using Json = nlohmann::ordered_json;  // keeps the landmark file's key order

const std::vector<std::string> kVariants = {
    "subdivided", "decimated", "holes", "anisotropic", "split_part", "noise", "rotated_scaled"};

// Bad command line or input: exit status 2, message "<source>: <problem>".
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& source, const std::string& problem)
      : std::runtime_error(source + ": " + problem) {}
};

struct Options {
  std::string variant;        // --variant: one of kVariants
  std::uint64_t seed = 0;     // --seed: any unsigned 64-bit integer (required)
  bool seed_given = false;    // whether --seed was on the command line
  std::string in;             // --in: input mesh (OFF, OBJ, PLY, STL)
  std::string out;            // --out: output OFF file
  std::string landmarks;      // --landmarks: input evbatch.landmarks.v1 file (optional)
  std::string landmarks_out;  // --landmarks-out: output landmark file (with --landmarks)
};

// Fixed parameters of the variants (docs/robustness.md lists them).
constexpr int kSubdivisionSteps = 1;           // subdivided: Loop steps (4x vertices per step)
constexpr double kDecimatedVertices = 1500.0;  // decimated: target vertex count (at most half)
constexpr int kMinHoles = 5;                   // holes: fewest holes
constexpr int kMaxHoles = 20;                  // holes: most holes
constexpr double kHoleSpacing = 0.05;          // holes: min seed distance, x bbox diagonal
constexpr int kHoleAttemptsPerHole = 200;      // holes: seed draws per hole before giving up
constexpr double kStretch = 4.0;               // anisotropic: stretch factor along the axis
constexpr int kRemeshIterations = 3;           // anisotropic: isotropic_remeshing iterations
constexpr double kRemeshEdgeFactor = 1.07;     // anisotropic: target edge x this (see below)
constexpr double kSplitRadiusFactor = 0.7;     // split_part: r = this x |head_j - front_j|
constexpr double kSplitFallbackRadius = 0.15;  // split_part: r = this x diag without landmarks
constexpr double kSplitInnerFraction = 0.8;    // split_part: body = faces outside this x r
constexpr double kNoiseAmplitude = 0.002;      // noise: max displacement, x bbox diagonal
constexpr double kMinScale = 0.1;              // rotated_scaled: smallest scale factor
constexpr double kMaxScale = 10.0;             // rotated_scaled: largest scale factor

std::string usage() {
  return "usage: evbatch_mesh_variant --variant NAME --seed S --in MESH --out OUT.off\n"
         "           [--landmarks IN.json --landmarks-out OUT.json]\n"
         "variants: subdivided decimated holes anisotropic split_part noise rotated_scaled\n";
}

Options parse_command_line(int argc, char** argv) {
  Options options;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--help" || arg == "-h") {
      std::cout << usage();
      std::exit(0);
    }
    if (i + 1 >= argc) throw InputError("command line", arg + " needs a value");
    const std::string value = argv[++i];
    if (arg == "--variant") {
      options.variant = value;
    } else if (arg == "--seed") {
      const bool digits = !value.empty() && value.size() <= 20 &&
                          std::all_of(value.begin(), value.end(),
                                      [](unsigned char c) { return std::isdigit(c) != 0; });
      std::size_t used = 0;
      unsigned long long parsed = 0;
      try {
        if (digits) parsed = std::stoull(value, &used);
      } catch (const std::out_of_range&) {
        used = 0;
      }
      if (!digits || used != value.size()) {
        throw InputError("command line",
                         "--seed must be an unsigned 64-bit integer, got '" + value + "'");
      }
      options.seed = parsed;
      options.seed_given = true;
    } else if (arg == "--in") {
      options.in = value;
    } else if (arg == "--out") {
      options.out = value;
    } else if (arg == "--landmarks") {
      options.landmarks = value;
    } else if (arg == "--landmarks-out") {
      options.landmarks_out = value;
    } else {
      throw InputError("command line", "unknown option '" + arg + "'\n" + usage());
    }
  }
  if (options.variant.empty())
    throw InputError("command line", "--variant is required\n" + usage());
  if (std::find(kVariants.begin(), kVariants.end(), options.variant) == kVariants.end()) {
    throw InputError("command line", "unknown variant '" + options.variant +
                                         "' (expected subdivided, decimated, holes, anisotropic, "
                                         "split_part, noise or rotated_scaled)");
  }
  if (!options.seed_given) throw InputError("command line", "--seed is required");
  if (options.in.empty()) throw InputError("command line", "--in is required");
  if (options.out.empty()) throw InputError("command line", "--out is required");
  if (options.landmarks.empty() != options.landmarks_out.empty()) {
    throw InputError("command line", "--landmarks and --landmarks-out go together");
  }
  return options;
}

// Seeded random numbers made only from std::mt19937_64's integers (the standard's distributions
// differ between libraries).
class Random {
 public:
  Random(std::uint64_t seed, const std::string& variant) {
    std::uint64_t name_hash = 1469598103934665603ull;  // FNV-1a of the variant name
    for (unsigned char c : variant) {
      name_hash ^= c;
      name_hash *= 1099511628211ull;
    }
    std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                           static_cast<std::uint32_t>(name_hash),
                           static_cast<std::uint32_t>(name_hash >> 32)};
    engine_.seed(sequence);
  }
  // Uniform in [0, 1): the top 53 bits of one draw.
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  // Uniform in [-1, 1).
  double symmetric() { return 2.0 * uniform() - 1.0; }
  // Integer in [0, n) (modulo; the bias is below 2^-40 for the sizes used here).
  std::uint64_t below(std::uint64_t n) { return engine_() % n; }
  // Uniform direction: rejection sampling in the unit ball (arithmetic and sqrt only).
  Eigen::Vector3d unit_vector() {
    for (;;) {
      const Eigen::Vector3d v(symmetric(), symmetric(), symmetric());
      const double n2 = v.squaredNorm();
      if (n2 > 1e-6 && n2 <= 1.0) return v / std::sqrt(n2);
    }
  }
  // Uniform rotation: a unit quaternion by rejection sampling in the 4-ball.
  Eigen::Matrix3d rotation() {
    for (;;) {
      const Eigen::Vector4d q(symmetric(), symmetric(), symmetric(), symmetric());
      const double n2 = q.squaredNorm();
      if (n2 > 1e-6 && n2 <= 1.0) {
        const Eigen::Vector4d u = q / std::sqrt(n2);
        return Eigen::Quaterniond(u[0], u[1], u[2], u[3]).toRotationMatrix();
      }
    }
  }

 private:
  std::mt19937_64 engine_;
};

Eigen::Vector3d to_eigen(const Point& p) { return {p.x(), p.y(), p.z()}; }
Point to_point(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

double bbox_diagonal(const std::vector<Eigen::Vector3d>& points) {
  if (points.empty()) return 0.0;
  Eigen::Vector3d lo = points.front(), hi = points.front();
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  return (hi - lo).norm();
}

// ---------------------------------------------------------------------------------------------
// Landmarks

struct Landmarks {
  Json doc;                             // the file as read (key order kept)
  std::vector<std::string> names;       // per landmark
  std::vector<Eigen::Vector3d> points;  // per landmark, input mesh coordinates
  std::optional<Eigen::Vector3d> find(const std::string& name) const {
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == name) return points[i];
    }
    return std::nullopt;
  }
};

Landmarks read_landmarks(const std::string& path, const evbatch::mesh::TriangleMesh& mesh) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open landmark file");
  Landmarks result;
  try {
    result.doc = Json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, std::string("invalid JSON: ") + e.what());
  }
  const Json& doc = result.doc;
  if (!doc.is_object()) throw InputError(path, "expected a JSON object");
  if (!doc.contains("format") || doc["format"] != "evbatch.landmarks.v1") {
    throw InputError(path, "format: must be \"evbatch.landmarks.v1\"");
  }
  if (!doc.contains("model") || !doc["model"].is_string()) {
    throw InputError(path, "model: missing or not a string");
  }
  if (!doc.contains("landmarks") || !doc["landmarks"].is_array()) {
    throw InputError(path, "landmarks: missing or not an array");
  }
  const auto& items = doc["landmarks"];
  for (std::size_t i = 0; i < items.size(); ++i) {
    const Json& item = items[i];
    const std::string where = "landmarks[" + std::to_string(i) + "]";
    if (!item.is_object()) throw InputError(path, where + ": not an object");
    if (!item.contains("name") || !item["name"].is_string() ||
        item["name"].get<std::string>().empty()) {
      throw InputError(path, where + ".name: missing or not a non-empty string");
    }
    if (!item.contains("kind") || (item["kind"] != "terminal" && item["kind"] != "junction")) {
      throw InputError(path, where + ".kind: must be \"terminal\" or \"junction\"");
    }
    const bool has_point = item.contains("point");
    const bool has_vertex = item.contains("vertex");
    if (has_point == has_vertex) {
      throw InputError(path, where + ": needs exactly one of \"point\" and \"vertex\"");
    }
    Eigen::Vector3d p;
    if (has_point) {
      const Json& a = item["point"];
      if (!a.is_array() || a.size() != 3 ||
          !std::all_of(a.begin(), a.end(), [](const Json& c) { return c.is_number(); })) {
        throw InputError(path, where + ".point: not an array of 3 numbers");
      }
      p = Eigen::Vector3d(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
      if (!p.allFinite()) throw InputError(path, where + ".point: not finite");
    } else {
      const Json& v = item["vertex"];
      if (!v.is_number_integer() || v.get<long long>() < 0 ||
          v.get<long long>() >= static_cast<long long>(mesh.vertices.size())) {
        throw InputError(path, where + ".vertex: not a vertex index of the mesh (0.." +
                                   std::to_string(mesh.vertices.size() - 1) + ")");
      }
      p = mesh.vertices[static_cast<std::size_t>(v.get<long long>())];
    }
    result.names.push_back(item["name"].get<std::string>());
    result.points.push_back(p);
  }
  return result;
}

// [x, y, z] with %.9g numbers (written as text: nlohmann's shortest-form output is not always
// the shortest).
std::string point_json(const Eigen::Vector3d& p) {
  char buffer[128];
  std::snprintf(buffer, sizeof buffer, "[%.9g, %.9g, %.9g]", p.x(), p.y(), p.z());
  return buffer;
}

// Compact JSON with ", " and ": " separators (one landmark per line in the output file).
std::string inline_json(const Json& value) {
  if (value.is_object()) {
    std::string s = "{";
    bool first = true;
    for (const auto& [key, item] : value.items()) {
      s += (first ? "" : ", ") + Json(key).dump() + ": " + inline_json(item);
      first = false;
    }
    return s + "}";
  }
  if (value.is_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < value.size(); ++i) s += (i ? ", " : "") + inline_json(value[i]);
    return s + "]";
  }
  return value.dump();
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string temp = path + ".tmp" + std::to_string(::getpid());
  {
    std::ofstream out(temp, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path, "cannot open for writing");
    out << text;
    out.flush();
    if (!out) throw InputError(path, "write failed");
  }
  std::error_code error;
  std::filesystem::rename(temp, path, error);
  if (error) {
    std::filesystem::remove(temp, error);
    throw InputError(path, "cannot rename the temporary file into place");
  }
}

void write_landmarks(const std::string& path, const Landmarks& landmarks,
                     const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& map,
                     bool map_is_identity, const std::string& mesh_name) {
  Json doc = landmarks.doc;
  doc["mesh"] = mesh_name;  // replaces in place, or appended when absent
  std::string text = "{\n";
  bool first = true;
  for (const auto& [key, value] : doc.items()) {
    text += first ? "" : ",\n";
    first = false;
    if (key != "landmarks") {
      text += "  " + Json(key).dump() + ": " + inline_json(value);
      continue;
    }
    text += "  \"landmarks\": [";
    for (std::size_t i = 0; i < value.size(); ++i) {
      text += i ? ",\n    {" : "\n    {";
      // "vertex" becomes "point" in its place; points are mapped unless the map is the identity
      // (then the input's numbers are kept as written).
      const bool convert = value[i].contains("vertex") || !map_is_identity;
      bool first_key = true;
      for (const auto& [item_key, item_value] : value[i].items()) {
        text += first_key ? "" : ", ";
        first_key = false;
        if ((item_key == "vertex" || item_key == "point") && convert) {
          text += "\"point\": " + point_json(map(landmarks.points[i]));
        } else {
          text += Json(item_key).dump() + ": " + inline_json(item_value);
        }
      }
      text += "}";
    }
    text += value.empty() ? "]" : "\n  ]";
  }
  text += "\n}\n";
  write_atomically(path, text);
}

// ---------------------------------------------------------------------------------------------
// Meshes

using Soup = evbatch::mesh::TriangleMesh;

std::string off_text(const Soup& soup) {
  std::string text = "OFF\n" + std::to_string(soup.vertices.size()) + " " +
                     std::to_string(soup.triangles.size()) + " 0\n";
  char buffer[128];
  for (const auto& v : soup.vertices) {
    std::snprintf(buffer, sizeof buffer, "%.9g %.9g %.9g\n", v.x(), v.y(), v.z());
    text += buffer;
  }
  for (const auto& t : soup.triangles) {
    std::snprintf(buffer, sizeof buffer, "3 %d %d %d\n", t[0], t[1], t[2]);
    text += buffer;
  }
  return text;
}

// The soup as a CGAL Surface_mesh (vertex i of the soup = vertex i of the mesh, isolated vertices
// included). Throws InputError when the soup is not an oriented 2-manifold (CGAL's
// is_polygon_soup_a_polygon_mesh); closed/one component are checked by the variants that need it.
Mesh to_surface_mesh(const Soup& soup, const std::string& path, const std::string& variant) {
  std::vector<Point> points;
  points.reserve(soup.vertices.size());
  for (const auto& v : soup.vertices) points.push_back(to_point(v));
  std::vector<std::array<std::size_t, 3>> polygons;
  polygons.reserve(soup.triangles.size());
  for (const auto& t : soup.triangles) {
    polygons.push_back({static_cast<std::size_t>(t[0]), static_cast<std::size_t>(t[1]),
                        static_cast<std::size_t>(t[2])});
  }
  if (!PMP::is_polygon_soup_a_polygon_mesh(polygons)) {
    throw InputError(path,
                     "not a consistently oriented 2-manifold triangle mesh (non-manifold "
                     "edges or vertices, repeated or degenerate faces); variant " +
                         variant + " needs one");
  }
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  return mesh;
}

// The variant's output as a Surface_mesh, for checking what a variant promises; a failure here is
// a bug of this tool (exit status 1), not an input problem.
Mesh output_mesh(const Soup& soup, const std::string& variant) {
  try {
    return to_surface_mesh(soup, "<" + variant + " output>", variant);
  } catch (const InputError& e) {
    throw std::runtime_error(std::string("internal error: ") + e.what());
  }
}

// Number of components of the mesh (faces joined by edges) and of boundary edges.
std::size_t component_count(Mesh mesh) {  // a copy: adds a property map
  auto component = mesh.add_property_map<FaceIndex, std::size_t>("f:evbatch_component", 0).first;
  return PMP::connected_components(mesh, component);
}

std::size_t boundary_edge_count(const Mesh& mesh) {
  std::size_t count = 0;
  for (auto e : mesh.edges()) count += mesh.is_border(e) ? 1 : 0;
  return count;
}

void require_closed_single_component(const Mesh& mesh, const std::string& path,
                                     const std::string& variant) {
  const std::size_t border = boundary_edge_count(mesh);
  if (border > 0) {
    throw InputError(path, "has " + std::to_string(border) + " boundary edges; variant " + variant +
                               " needs a closed mesh");
  }
  const std::size_t components = component_count(mesh);
  if (components != 1) {
    throw InputError(path, "has " + std::to_string(components) + " components; variant " + variant +
                               " needs a single-component mesh");
  }
}

// The input as a halfedge mesh without isolated vertices (compacted): what every variant that
// edits the surface starts from.
Mesh clean_surface_mesh(const Soup& input, const std::string& path, const std::string& variant) {
  Mesh mesh = to_surface_mesh(input, path, variant);
  PMP::remove_isolated_vertices(mesh);
  mesh.collect_garbage();
  return mesh;
}

// The mesh as a soup: isolated vertices dropped, vertices in index order.
Soup to_soup(Mesh mesh) {
  PMP::remove_isolated_vertices(mesh);
  mesh.collect_garbage();
  Soup soup;
  soup.vertices.reserve(mesh.number_of_vertices());
  for (auto v : mesh.vertices()) soup.vertices.push_back(to_eigen(mesh.point(v)));
  for (auto f : mesh.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if (k < 3) t[k] = static_cast<int>(v.idx());
      ++k;
    }
    if (k != 3) throw std::runtime_error("internal error: a non-triangle face in the output");
    soup.triangles.push_back(t);
  }
  return soup;
}

// The faces `selected` of `mesh` (flags by face index) as a soup with their own vertices (those
// used, in index order), appended to `out`.
void append_faces(const Mesh& mesh, const std::vector<bool>& selected, Soup& out) {
  std::vector<int> new_index(mesh.number_of_vertices(), -1);
  for (auto f : mesh.faces()) {
    if (!selected[f.idx()]) continue;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) new_index[v.idx()] = 0;
  }
  for (auto v : mesh.vertices()) {
    if (new_index[v.idx()] < 0) continue;
    new_index[v.idx()] = static_cast<int>(out.vertices.size());
    out.vertices.push_back(to_eigen(mesh.point(v)));
  }
  for (auto f : mesh.faces()) {
    if (!selected[f.idx()]) continue;
    std::array<int, 3> t{};
    int k = 0;
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) t[k++] = new_index[v.idx()];
    out.triangles.push_back(t);
  }
}

// Edge-connected components of the selected faces: a component id per face (-1 unselected),
// and the number of components. Ids follow the smallest face index of each component.
std::pair<std::vector<int>, int> selected_components(const Mesh& mesh,
                                                     const std::vector<bool>& selected) {
  std::vector<int> id(mesh.number_of_faces(), -1);
  int count = 0;
  for (auto f : mesh.faces()) {
    if (!selected[f.idx()] || id[f.idx()] >= 0) continue;
    std::vector<FaceIndex> stack = {f};
    id[f.idx()] = count;
    while (!stack.empty()) {
      const FaceIndex g = stack.back();
      stack.pop_back();
      for (auto h : CGAL::halfedges_around_face(mesh.halfedge(g), mesh)) {
        const FaceIndex n = mesh.face(mesh.opposite(h));
        if (n == Mesh::null_face() || !selected[n.idx()] || id[n.idx()] >= 0) continue;
        id[n.idx()] = count;
        stack.push_back(n);
      }
    }
    ++count;
  }
  return {id, count};
}

// Grows `selected` (flags by face index) with CGAL::expand_face_selection_for_removal so that
// removing it leaves no non-manifold vertex.
void expand_for_removal(Mesh& mesh, std::vector<bool>& selected) {
  auto flag = mesh.add_property_map<FaceIndex, bool>("f:evbatch_selected", false).first;
  std::vector<FaceIndex> faces;
  for (auto f : mesh.faces()) {
    if (selected[f.idx()]) {
      flag[f] = true;
      faces.push_back(f);
    }
  }
  CGAL::expand_face_selection_for_removal(faces, mesh, flag);
  for (auto f : mesh.faces()) selected[f.idx()] = flag[f];
  mesh.remove_property_map(flag);
}

struct Result {
  Soup soup;                                                    // the output mesh
  std::function<Eigen::Vector3d(const Eigen::Vector3d&)> map =  // input -> output coordinates
      [](const Eigen::Vector3d& p) { return p; };
  bool map_is_identity = true;  // positions stay (landmark points are written unchanged)
  std::string note;             // what was done, for the one-line report on stdout
};

std::string fixed(double x, int digits) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", digits, x);
  return buffer;
}

Result subdivided(const Soup& input, const std::string& path) {
  Mesh mesh = to_surface_mesh(input, path, "subdivided");
  CGAL::Subdivision_method_3::Loop_subdivision(
      mesh, CGAL::parameters::number_of_iterations(kSubdivisionSteps));
  Result result;
  result.soup = to_soup(mesh);
  result.note = "Loop subdivision, " + std::to_string(kSubdivisionSteps) + " step";
  return result;
}

Result decimated(const Soup& input, const std::string& path) {
  Mesh mesh = clean_surface_mesh(input, path, "decimated");
  const double vertices = static_cast<double>(mesh.number_of_vertices());
  const double target = std::min(kDecimatedVertices, 0.5 * vertices);
  // Edges scale with vertices (E ~ 3V on a closed mesh): stop at the input's ratio times target.
  const auto target_edges = static_cast<std::size_t>(
      std::llround(static_cast<double>(mesh.number_of_edges()) * target / vertices));
  SMS::Count_stop_predicate<Mesh> stop(target_edges);
  SMS::edge_collapse(mesh, stop,
                     CGAL::parameters::get_cost(SMS::LindstromTurk_cost<Mesh>())
                         .get_placement(SMS::LindstromTurk_placement<Mesh>()));
  Result result;
  result.soup = to_soup(mesh);
  result.note = "LindstromTurk edge collapse to " + std::to_string(target_edges) + " edges";
  return result;
}

Result holes(const Soup& input, const std::string& path, Random& random) {
  Mesh mesh = clean_surface_mesh(input, path, "holes");
  require_closed_single_component(mesh, path, "holes");
  const std::size_t vertex_count = mesh.number_of_vertices();
  std::vector<Eigen::Vector3d> positions;
  for (auto v : mesh.vertices()) positions.push_back(to_eigen(mesh.point(v)));
  const double spacing = kHoleSpacing * bbox_diagonal(positions);

  const int wanted = kMinHoles + static_cast<int>(random.below(kMaxHoles - kMinHoles + 1));
  std::vector<bool> removed(mesh.number_of_faces(), false);
  std::vector<bool> blocked(vertex_count, false);  // patch vertices and their neighbours
  std::vector<Eigen::Vector3d> centres;
  int one_ring = 0, two_ring = 0;
  auto face_flag = mesh.add_property_map<FaceIndex, bool>("f:evbatch_patch", false).first;
  auto vertex_flag = mesh.add_property_map<VertexIndex, bool>("v:evbatch_patch", false).first;
  for (int attempt = 0;
       attempt < kHoleAttemptsPerHole * wanted && static_cast<int>(centres.size()) < wanted;
       ++attempt) {
    const VertexIndex seed(static_cast<Mesh::size_type>(random.below(vertex_count)));
    const unsigned rings = 1 + static_cast<unsigned>(random.below(2));
    if (blocked[seed.idx()]) continue;
    const Eigen::Vector3d centre = positions[seed.idx()];
    if (std::any_of(centres.begin(), centres.end(),
                    [&](const Eigen::Vector3d& c) { return (c - centre).norm() < spacing; })) {
      continue;
    }
    // The patch: the faces around the seed (1 ring), grown by CGAL's selection expansion.
    std::vector<FaceIndex> patch;
    for (auto f : CGAL::faces_around_target(mesh.halfedge(seed), mesh)) {
      face_flag[f] = true;
      patch.push_back(f);
    }
    CGAL::expand_face_selection(std::vector<FaceIndex>(patch), mesh, rings - 1, face_flag,
                                std::back_inserter(patch));
    // Accept only a topological disk (V - E + F = 1 and a simple boundary loop) that shares no
    // vertex with an earlier patch's closed 1-ring: then the holes are disjoint loops and the
    // surface stays one manifold component.
    std::set<std::size_t> patch_vertices, patch_edges;
    for (auto f : patch) {
      for (auto h : CGAL::halfedges_around_face(mesh.halfedge(f), mesh)) {
        patch_vertices.insert(mesh.target(h).idx());
        patch_edges.insert(mesh.edge(h).idx());
      }
    }
    std::map<std::size_t, int> degree;
    for (auto e : patch_edges) {
      const auto h = mesh.halfedge(Mesh::Edge_index(static_cast<Mesh::size_type>(e)));
      const bool inside = face_flag[mesh.face(h)];
      const bool outside = face_flag[mesh.face(mesh.opposite(h))];
      if (inside != outside) {
        ++degree[mesh.source(h).idx()];
        ++degree[mesh.target(h).idx()];
      }
    }
    const long euler = static_cast<long>(patch_vertices.size()) -
                       static_cast<long>(patch_edges.size()) + static_cast<long>(patch.size());
    bool ok = euler == 1 && !degree.empty();
    for (const auto& [v, d] : degree) ok = ok && d == 2;
    for (auto v : patch_vertices) ok = ok && !blocked[v];
    for (auto f : patch) face_flag[f] = false;
    if (!ok) continue;
    for (auto f : patch) removed[f.idx()] = true;
    std::vector<VertexIndex> ring;
    for (auto v : patch_vertices) {
      const VertexIndex vi(static_cast<Mesh::size_type>(v));
      vertex_flag[vi] = true;
      ring.push_back(vi);
    }
    CGAL::expand_vertex_selection(std::vector<VertexIndex>(ring), mesh, 1, vertex_flag,
                                  std::back_inserter(ring));
    for (auto v : ring) {
      blocked[v.idx()] = true;
      vertex_flag[v] = false;
    }
    centres.push_back(centre);
    (rings == 1 ? one_ring : two_ring) += 1;
  }
  mesh.remove_property_map(face_flag);
  mesh.remove_property_map(vertex_flag);
  if (static_cast<int>(centres.size()) < kMinHoles) {
    throw InputError(path, "holes: found room for only " + std::to_string(centres.size()) +
                               " spaced-apart holes (mesh too small)");
  }
  std::vector<bool> kept(removed.size());
  for (std::size_t f = 0; f < kept.size(); ++f) kept[f] = !removed[f];
  Result result;
  append_faces(mesh, kept, result.soup);
  // Check what was promised: one component, one boundary loop per hole.
  Mesh check = output_mesh(result.soup, "holes");
  std::vector<Mesh::Halfedge_index> cycles;
  PMP::extract_boundary_cycles(check, std::back_inserter(cycles));
  if (component_count(check) != 1 || cycles.size() != centres.size()) {
    throw std::runtime_error("internal error: holes output has " +
                             std::to_string(component_count(check)) + " components and " +
                             std::to_string(cycles.size()) + " boundary loops for " +
                             std::to_string(centres.size()) + " holes");
  }
  result.note = std::to_string(centres.size()) + " holes (" + std::to_string(one_ring) +
                " 1-ring, " + std::to_string(two_ring) + " 2-ring; " + std::to_string(wanted) +
                " drawn)";
  return result;
}

// p + (factor - 1) (p . axis) axis: scales by `factor` along the unit `axis`.
void stretch(Mesh& mesh, const Eigen::Vector3d& axis, double factor) {
  for (auto v : mesh.vertices()) {
    const Eigen::Vector3d p = to_eigen(mesh.point(v));
    mesh.point(v) = to_point(p + (factor - 1.0) * p.dot(axis) * axis);
  }
}

Result anisotropic(const Soup& input, const std::string& path, Random& random) {
  Mesh mesh = clean_surface_mesh(input, path, "anisotropic");
  require_closed_single_component(mesh, path, "anisotropic");
  const Eigen::Vector3d axis = random.unit_vector();
  const double vertices = static_cast<double>(mesh.number_of_vertices());
  stretch(mesh, axis, kStretch);
  // An equilateral mesh of edge L has about 2 A / (sqrt(3) L^2) vertices on area A;
  // isotropic_remeshing leaves about 14% more than that (SMAL_r), hence kRemeshEdgeFactor.
  const double area = PMP::area(mesh);
  const double edge = kRemeshEdgeFactor * std::sqrt(2.0 * area / (std::sqrt(3.0) * vertices));
  PMP::isotropic_remeshing(mesh.faces(), edge, mesh,
                           CGAL::parameters::number_of_iterations(kRemeshIterations));
  mesh.collect_garbage();
  stretch(mesh, axis, 1.0 / kStretch);
  Result result;
  result.soup = to_soup(mesh);
  result.note = "remeshed at edge " + fixed(edge, 6) + " stretched x" + fixed(kStretch, 1) +
                " along (" + fixed(axis.x(), 4) + ", " + fixed(axis.y(), 4) + ", " +
                fixed(axis.z(), 4) + ")";
  return result;
}

Result split_part(const Soup& input, const std::string& path, const Landmarks* landmarks,
                  Random& random) {
  Mesh mesh = clean_surface_mesh(input, path, "split_part");
  require_closed_single_component(mesh, path, "split_part");
  std::vector<Eigen::Vector3d> positions;
  for (auto v : mesh.vertices()) positions.push_back(to_eigen(mesh.point(v)));
  auto nearest_vertex = [&](const Eigen::Vector3d& p) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < positions.size(); ++i) {
      if ((positions[i] - p).squaredNorm() < (positions[best] - p).squaredNorm()) best = i;
    }
    return best;
  };
  // Centre, radius and the vertex the head grows from (docs/robustness.md).
  const auto head = landmarks ? landmarks->find("head_junction") : std::nullopt;
  const auto nose = landmarks ? landmarks->find("nose") : std::nullopt;
  const auto front = landmarks ? landmarks->find("front_junction") : std::nullopt;
  Eigen::Vector3d centre;
  double radius = 0.0;
  std::string how;
  const std::size_t random_vertex = random.below(positions.size());  // drawn in every case
  if (head || nose) {
    centre = head ? *head : *nose;
    how = head ? "head_junction" : "nose";
  } else {
    centre = positions[random_vertex];
    how = "seeded vertex " + std::to_string(random_vertex);
  }
  if ((head || nose) && front && (*front - centre).norm() > 0.0) {
    radius = kSplitRadiusFactor * (*front - centre).norm();
    how += ", r = " + fixed(kSplitRadiusFactor, 2) + " x |" + how + " - front_junction|";
  } else {
    radius = kSplitFallbackRadius * bbox_diagonal(positions);
    how += ", r = " + fixed(kSplitFallbackRadius, 2) + " x bbox diagonal";
  }
  const std::size_t grow_from = nearest_vertex(centre);

  const std::size_t face_count = mesh.number_of_faces();
  auto all_within = [&](FaceIndex f, double r) {
    for (auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh)) {
      if ((positions[v.idx()] - centre).norm() > r) return false;
    }
    return true;
  };
  auto component_at = [&](const std::vector<bool>& selected) {
    // The component of `selected` that has a face at `grow_from` (all false when none has).
    const auto [id, count] = selected_components(mesh, selected);
    int wanted = -1;
    for (auto f : CGAL::faces_around_target(
             mesh.halfedge(VertexIndex(static_cast<Mesh::size_type>(grow_from))), mesh)) {
      if (f != Mesh::null_face() && id[f.idx()] >= 0) {
        wanted = id[f.idx()];
        break;
      }
    }
    std::vector<bool> out(face_count, false);
    for (std::size_t f = 0; f < face_count; ++f) out[f] = wanted >= 0 && id[f] == wanted;
    return out;
  };
  std::vector<bool> inner(face_count), outer_core(face_count);
  for (auto f : mesh.faces()) {
    inner[f.idx()] = all_within(f, radius);
    outer_core[f.idx()] = all_within(f, kSplitInnerFraction * radius);
  }
  const std::vector<bool> part = component_at(inner);  // component 1 before the pieces below
  std::vector<bool> core = component_at(outer_core);
  for (std::size_t f = 0; f < face_count; ++f) core[f] = core[f] && part[f];
  if (std::none_of(core.begin(), core.end(), [](bool b) { return b; })) {
    throw InputError(path, "split_part: no face within " + fixed(kSplitInnerFraction, 1) +
                               " r of the centre (" + how + ")");
  }
  // Body (component 2): the largest piece of what is left without the core, the core grown so
  // that its removal leaves no non-manifold vertex; the other pieces (e.g. ear tips outside the
  // sphere) belong to the head.
  expand_for_removal(mesh, core);
  std::vector<bool> rest(face_count);
  for (std::size_t f = 0; f < face_count; ++f) rest[f] = !core[f];
  const auto [rest_id, rest_count] = selected_components(mesh, rest);
  std::vector<std::size_t> sizes(static_cast<std::size_t>(rest_count), 0);
  for (int id : rest_id) {
    if (id >= 0) ++sizes[static_cast<std::size_t>(id)];
  }
  if (sizes.empty()) throw InputError(path, "split_part: the head region covers the whole mesh");
  const int body_id =
      static_cast<int>(std::max_element(sizes.begin(), sizes.end()) - sizes.begin());
  std::vector<bool> body(face_count), not_head(face_count);
  for (std::size_t f = 0; f < face_count; ++f) {
    body[f] = rest_id[f] == body_id;
    not_head[f] = body[f] && !part[f];
  }
  // Head: everything but the body's part outside r, trimmed the same way (CGAL) to a manifold.
  expand_for_removal(mesh, not_head);
  std::vector<bool> head_faces(face_count);
  for (std::size_t f = 0; f < face_count; ++f) head_faces[f] = !not_head[f];
  head_faces = component_at(head_faces);
  std::size_t head_size = 0, body_size = 0, overlap = 0;
  double head_area = 0.0, total_area = 0.0;
  for (auto f : mesh.faces()) {
    const std::size_t i = f.idx();
    if (!head_faces[i] && !body[i]) {
      throw std::runtime_error("internal error: split_part lost face " + std::to_string(i));
    }
    head_size += head_faces[i] ? 1 : 0;
    body_size += body[i] ? 1 : 0;
    overlap += head_faces[i] && body[i] ? 1 : 0;
    const double area = PMP::face_area(f, mesh);
    total_area += area;
    head_area += head_faces[i] ? area : 0.0;
  }
  if (head_area > 0.5 * total_area) {
    throw InputError(path, "split_part: the head region has " +
                               fixed(100.0 * head_area / total_area, 1) +
                               "% of the surface area, more than half (" + how + ")");
  }
  Result result;
  append_faces(mesh, head_faces, result.soup);
  append_faces(mesh, body, result.soup);
  // Each part must be a manifold mesh with boundary; together two components.
  Mesh check = output_mesh(result.soup, "split_part");
  if (component_count(check) != 2 || boundary_edge_count(check) == 0) {
    throw std::runtime_error("internal error: split_part output has " +
                             std::to_string(component_count(check)) + " components");
  }
  result.note = "head " + std::to_string(head_size) + " faces (" +
                fixed(100.0 * head_area / total_area, 1) + "% of the area), body " +
                std::to_string(body_size) + " faces, overlap " + std::to_string(overlap) + " (" +
                how + " = " + fixed(radius, 6) + ")";
  return result;
}

Result noise(const Soup& input, Random& random) {
  const double amplitude = kNoiseAmplitude * bbox_diagonal(input.vertices);
  Result result;
  result.soup = input;
  for (auto& v : result.soup.vertices) {
    const Eigen::Vector3d direction = random.unit_vector();
    v += (amplitude * random.uniform()) * direction;
  }
  result.note = "displacements up to " + fixed(amplitude, 6);
  return result;
}

Result rotated_scaled(const Soup& input, Random& random) {
  const Eigen::Matrix3d rotation = random.rotation();
  // Log-uniform in [kMinScale, kMaxScale].
  const double scale = kMinScale * std::pow(kMaxScale / kMinScale, random.uniform());
  Result result;
  result.map = [rotation, scale](const Eigen::Vector3d& p) -> Eigen::Vector3d {
    return scale * (rotation * p);
  };
  result.map_is_identity = false;
  result.soup = input;
  for (auto& v : result.soup.vertices) v = result.map(v);
  const Eigen::AngleAxisd angle_axis(rotation);
  result.note = "scale " + fixed(scale, 6) + ", rotation " +
                fixed(angle_axis.angle() * 180.0 / M_PI, 3) + " deg about (" +
                fixed(angle_axis.axis().x(), 4) + ", " + fixed(angle_axis.axis().y(), 4) + ", " +
                fixed(angle_axis.axis().z(), 4) + ")";
  return result;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options options = parse_command_line(argc, argv);
    const Soup input = evbatch::mesh::read_mesh(options.in);
    std::optional<Landmarks> landmarks;
    if (!options.landmarks.empty()) landmarks = read_landmarks(options.landmarks, input);
    Random random(options.seed, options.variant);
    Result result;
    const std::string& v = options.variant;
    if (v == "subdivided") {
      result = subdivided(input, options.in);
    } else if (v == "decimated") {
      result = decimated(input, options.in);
    } else if (v == "holes") {
      result = holes(input, options.in, random);
    } else if (v == "anisotropic") {
      result = anisotropic(input, options.in, random);
    } else if (v == "split_part") {
      result = split_part(input, options.in, landmarks ? &*landmarks : nullptr, random);
    } else if (v == "noise") {
      result = noise(input, random);
    } else {
      result = rotated_scaled(input, random);
    }
    if (landmarks) {
      write_landmarks(options.landmarks_out, *landmarks, result.map, result.map_is_identity,
                      std::filesystem::path(options.out).filename().string());
    }
    write_atomically(options.out, off_text(result.soup));
    std::cout << "evbatch_mesh_variant: " << v << " seed " << options.seed << ": " << options.in
              << " (" << input.vertices.size() << " vertices, " << input.triangles.size()
              << " faces) -> " << options.out << " (" << result.soup.vertices.size()
              << " vertices, " << result.soup.triangles.size() << " faces): " << result.note
              << "\n";
    return 0;
  } catch (const InputError& e) {
    std::cerr << "evbatch_mesh_variant: error: " << e.what() << "\n";
    return 2;
  } catch (const evbatch::mesh::MeshError& e) {
    std::cerr << "evbatch_mesh_variant: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "evbatch_mesh_variant: error: " << e.what() << "\n";
    return 1;
  }
}
