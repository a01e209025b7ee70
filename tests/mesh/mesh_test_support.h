#pragma once
// Helpers for the mesh suites: temp files and small hand-built meshes.

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "evbatch/mesh/triangle_mesh.h"

namespace evbatch::mesh::testing {

// A fresh directory under the system temp dir, removed on destruction.
class TempDir {
 public:
  TempDir() {
    std::random_device device;
    path_ = std::filesystem::temp_directory_path() /
            ("evbatch_mesh_test_" + std::to_string(device()) + std::to_string(device()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  [[nodiscard]] std::string write(const std::string& name, const std::string& content) const {
    const std::string file = (path_ / name).string();
    std::ofstream(file, std::ios::binary) << content;
    return file;
  }
  [[nodiscard]] std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

// Closed UV ellipsoid with semi-axes (a, b, c): `rings` latitude bands, `segments` longitudes.
inline TriangleMesh ellipsoid(double a, double b, double c, int rings, int segments) {
  TriangleMesh mesh;
  mesh.vertices.emplace_back(0, 0, c);
  for (int r = 1; r < rings; ++r) {
    const double theta = M_PI * r / rings;
    for (int s = 0; s < segments; ++s) {
      const double phi = 2 * M_PI * s / segments;
      mesh.vertices.emplace_back(a * std::sin(theta) * std::cos(phi),
                                 b * std::sin(theta) * std::sin(phi), c * std::cos(theta));
    }
  }
  mesh.vertices.emplace_back(0, 0, -c);
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  auto ring_vertex = [segments](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s)
    mesh.triangles.push_back({0, ring_vertex(1, s), ring_vertex(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      mesh.triangles.push_back(
          {ring_vertex(r, s), ring_vertex(r + 1, s), ring_vertex(r + 1, s + 1)});
      mesh.triangles.push_back(
          {ring_vertex(r, s), ring_vertex(r + 1, s + 1), ring_vertex(r, s + 1)});
    }
  }
  for (int s = 0; s < segments; ++s) {
    mesh.triangles.push_back({south, ring_vertex(rings - 1, s + 1), ring_vertex(rings - 1, s)});
  }
  return mesh;
}

// Closed, outward-oriented tetrahedron translated by (x, y, z).
inline TriangleMesh tetrahedron(double x = 0, double y = 0, double z = 0) {
  TriangleMesh mesh;
  mesh.vertices = {{x, y, z}, {x + 1, y, z}, {x, y + 1, z}, {x, y, z + 1}};
  mesh.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  return mesh;
}

inline void append(TriangleMesh* into, const TriangleMesh& other) {
  const int offset = static_cast<int>(into->vertices.size());
  into->vertices.insert(into->vertices.end(), other.vertices.begin(), other.vertices.end());
  for (auto t : other.triangles)
    into->triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

// The same surface listed in another order: vertices permuted, triangles shuffled and each
// triangle's corners rotated (orientation kept), all drawn from `seed`. new_index[v] (when given)
// is the new index of input vertex v.
inline TriangleMesh shuffled(const TriangleMesh& mesh, unsigned seed,
                             std::vector<int>* new_index = nullptr) {
  std::mt19937 random(seed);
  std::vector<int> index(mesh.vertices.size());
  for (std::size_t v = 0; v < index.size(); ++v) index[v] = static_cast<int>(v);
  std::shuffle(index.begin(), index.end(), random);
  TriangleMesh out;
  out.vertices.resize(mesh.vertices.size());
  for (std::size_t v = 0; v < index.size(); ++v) out.vertices[index[v]] = mesh.vertices[v];
  for (const auto& t : mesh.triangles) {
    std::array<int, 3> u = {index[t[0]], index[t[1]], index[t[2]]};
    std::rotate(u.begin(), u.begin() + static_cast<int>(random() % 3), u.end());
    out.triangles.push_back(u);
  }
  std::shuffle(out.triangles.begin(), out.triangles.end(), random);
  if (new_index != nullptr) *new_index = index;
  return out;
}

inline std::string to_off(const TriangleMesh& mesh) {
  std::string out = "OFF\n" + std::to_string(mesh.vertices.size()) + " " +
                    std::to_string(mesh.triangles.size()) + " 0\n";
  for (const auto& p : mesh.vertices) {
    out += std::to_string(p.x()) + " " + std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
  }
  for (const auto& t : mesh.triangles) {
    out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) +
           "\n";
  }
  return out;
}

}  // namespace evbatch::mesh::testing
