#pragma once
// Plain triangle soup/mesh used at the boundary of the mesh module. No CGAL types.

#include <Eigen/Core>
#include <array>
#include <stdexcept>
#include <string>
#include <vector>

namespace evbatch::mesh {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;      // model coordinates
  std::vector<std::array<int, 3>> triangles;  // 0-based indices into vertices
};

// Thrown for unreadable or invalid meshes; the message names the file (or "<mesh>" for
// in-memory data) and the problem.
class MeshError : public std::runtime_error {
 public:
  MeshError(const std::string& source, const std::string& problem)
      : std::runtime_error(source + ": " + problem), source_(source), problem_(problem) {}
  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] const std::string& problem() const { return problem_; }

 private:
  std::string source_;
  std::string problem_;
};

}  // namespace evbatch::mesh
