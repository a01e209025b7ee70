#include "evbatch/mesh/read_mesh.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/polygon_soup_io.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <vector>

namespace evbatch::mesh {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = Kernel::Point_3;

std::string lowercase_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  if (!ext.empty() && ext.front() == '.') ext.erase(0, 1);
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The CGAL readers reject "nan"/"inf" tokens as unparsable; look for them so the error says why.
bool text_mentions_non_finite(const std::string& path) {
  std::ifstream in(path);
  std::string token;
  while (in >> token) {
    std::string lower = token;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (lower.find("nan") != std::string::npos || lower.find("inf") != std::string::npos) {
      return true;
    }
  }
  return false;
}

}  // namespace

TriangleMesh read_mesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code error;
  if (!fs::exists(path, error)) throw MeshError(path, "file does not exist");
  if (fs::is_directory(path, error)) throw MeshError(path, "is a directory, not a mesh file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw MeshError(path, "cannot open file for reading");
  }
  if (fs::file_size(path, error) == 0) throw MeshError(path, "empty file");

  const std::string ext = lowercase_extension(path);
  std::vector<Point> points;
  std::vector<std::vector<std::size_t>> polygons;
  const auto params = CGAL::parameters::verbose(false);
  bool ok = false;
  if (ext == "off") {
    ok = CGAL::IO::read_OFF(path, points, polygons, params);
  } else if (ext == "obj") {
    ok = CGAL::IO::read_OBJ(path, points, polygons, params);
  } else if (ext == "ply") {
    ok = CGAL::IO::read_PLY(path, points, polygons, params);
  } else if (ext == "stl") {
    ok = CGAL::IO::read_STL(path, points, polygons, params);
  } else {
    throw MeshError(path,
                    "unknown mesh file extension '" + ext + "' (expected off, obj, ply or stl)");
  }
  if (!ok) {
    if (ext != "ply" && ext != "stl" && text_mentions_non_finite(path)) {
      throw MeshError(path, "NaN or infinite vertex coordinate");
    }
    throw MeshError(path, "cannot parse as " + ext +
                              " (malformed or truncated file, or a face index out of range)");
  }

  TriangleMesh mesh;
  mesh.vertices.reserve(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector3d p(points[i].x(), points[i].y(), points[i].z());
    if (!p.allFinite()) {
      throw MeshError(path, "NaN or infinite coordinate at vertex " + std::to_string(i));
    }
    mesh.vertices.push_back(p);
  }
  if (mesh.vertices.empty()) throw MeshError(path, "no vertices");
  if (polygons.empty()) throw MeshError(path, "no faces");

  const std::size_t vertex_count = mesh.vertices.size();
  mesh.triangles.reserve(polygons.size());
  for (std::size_t f = 0; f < polygons.size(); ++f) {
    const auto& polygon = polygons[f];
    if (polygon.size() < 3) {
      throw MeshError(path, "face " + std::to_string(f) + " has " + std::to_string(polygon.size()) +
                                " corners (at least 3 needed)");
    }
    for (std::size_t corner : polygon) {
      if (corner >= vertex_count) {
        throw MeshError(path, "face " + std::to_string(f) + " has vertex index " +
                                  std::to_string(corner) + " out of range (" +
                                  std::to_string(vertex_count) + " vertices)");
      }
    }
    // Fan triangulation from the first corner.
    for (std::size_t k = 1; k + 1 < polygon.size(); ++k) {
      mesh.triangles.push_back({static_cast<int>(polygon[0]), static_cast<int>(polygon[k]),
                                static_cast<int>(polygon[k + 1])});
    }
  }
  return mesh;
}

}  // namespace evbatch::mesh
