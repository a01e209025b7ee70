#include "evbatch/mesh/check_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <numeric>
#include <tuple>

namespace evbatch::mesh {
namespace {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

std::string plural(int count, const std::string& singular, const std::string& plural_form) {
  return std::to_string(count) + " " + (count == 1 ? singular : plural_form);
}

}  // namespace

bool MeshCheck::closed_manifold_single_component() const {
  return triangles > 0 && components == 1 && degenerate_triangles == 0 && boundary_edges == 0 &&
         non_manifold_edges == 0 && non_manifold_vertices == 0 && isolated_vertices == 0 &&
         inconsistently_oriented_edges == 0 && out_of_range_triangles == 0 &&
         duplicate_triangles == 0;
}

std::vector<std::string> MeshCheck::problems() const {
  std::vector<std::string> out;
  if (triangles == 0) out.push_back("no triangles");
  if (out_of_range_triangles > 0) {
    out.push_back(plural(out_of_range_triangles, "triangle", "triangles") +
                  " with a vertex index out of range");
  }
  if (components > 1) out.push_back(std::to_string(components) + " connected components");
  if (degenerate_triangles > 0) {
    out.push_back(plural(degenerate_triangles, "degenerate triangle", "degenerate triangles"));
  }
  if (duplicate_triangles > 0) {
    out.push_back(plural(duplicate_triangles, "duplicate triangle", "duplicate triangles"));
  }
  if (boundary_edges > 0) out.push_back(plural(boundary_edges, "boundary edge", "boundary edges"));
  if (non_manifold_edges > 0) {
    out.push_back(plural(non_manifold_edges, "non-manifold edge", "non-manifold edges"));
  }
  if (non_manifold_vertices > 0) {
    out.push_back(plural(non_manifold_vertices, "non-manifold vertex", "non-manifold vertices"));
  }
  if (isolated_vertices > 0) {
    out.push_back(plural(isolated_vertices, "isolated vertex", "isolated vertices"));
  }
  if (inconsistently_oriented_edges > 0) {
    out.push_back(plural(inconsistently_oriented_edges, "inconsistently oriented edge",
                         "inconsistently oriented edges"));
  }
  return out;
}

MeshCheck check_mesh(const TriangleMesh& mesh) {
  MeshCheck check;
  const int n = static_cast<int>(mesh.vertices.size());
  check.vertices = n;
  check.triangles = static_cast<int>(mesh.triangles.size());

  if (n > 0) {
    check.bbox_min = mesh.vertices.front();
    check.bbox_max = mesh.vertices.front();
    for (const auto& p : mesh.vertices) {
      check.bbox_min = check.bbox_min.cwiseMin(p);
      check.bbox_max = check.bbox_max.cwiseMax(p);
    }
    check.bbox_diagonal = (check.bbox_max - check.bbox_min).norm();
  }
  const double area_tolerance = kDegenerateAreaRelative * check.bbox_diagonal * check.bbox_diagonal;

  // Triangles usable for topology: indices in range and three distinct vertices.
  std::vector<int> topological;
  std::vector<std::array<int, 3>> sorted_triangles;
  std::vector<bool> referenced(n, false);
  UnionFind vertex_components(n);
  for (int t = 0; t < check.triangles; ++t) {
    const auto& tri = mesh.triangles[t];
    if (std::any_of(tri.begin(), tri.end(), [n](int v) { return v < 0 || v >= n; })) {
      ++check.out_of_range_triangles;
      continue;
    }
    for (int v : tri) referenced[v] = true;
    vertex_components.unite(tri[0], tri[1]);
    vertex_components.unite(tri[0], tri[2]);
    const bool repeated = tri[0] == tri[1] || tri[1] == tri[2] || tri[0] == tri[2];
    const Eigen::Vector3d cross = (mesh.vertices[tri[1]] - mesh.vertices[tri[0]])
                                      .cross(mesh.vertices[tri[2]] - mesh.vertices[tri[0]]);
    if (repeated || cross.norm() <= area_tolerance) ++check.degenerate_triangles;
    if (repeated) continue;
    topological.push_back(t);
    std::array<int, 3> key = tri;
    std::sort(key.begin(), key.end());
    sorted_triangles.push_back(key);
  }
  std::sort(sorted_triangles.begin(), sorted_triangles.end());
  for (std::size_t i = 1; i < sorted_triangles.size(); ++i) {
    if (sorted_triangles[i] == sorted_triangles[i - 1]) ++check.duplicate_triangles;
  }

  std::vector<bool> is_root_seen(n, false);
  for (int v = 0; v < n; ++v) {
    if (!referenced[v]) {
      ++check.isolated_vertices;
      continue;
    }
    const std::size_t root = vertex_components.find(v);
    if (!is_root_seen[root]) {
      is_root_seen[root] = true;
      ++check.components;
    }
  }

  // Undirected edges: (low, high, forward?) per triangle side.
  struct Side {
    int low, high;
    bool forward;
  };
  std::vector<Side> sides;
  sides.reserve(topological.size() * 3);
  for (int t : topological) {
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const int a = tri[k];
      const int b = tri[(k + 1) % 3];
      sides.push_back({std::min(a, b), std::max(a, b), a < b});
    }
  }
  std::sort(sides.begin(), sides.end(), [](const Side& x, const Side& y) {
    return std::tie(x.low, x.high, x.forward) < std::tie(y.low, y.high, y.forward);
  });
  for (std::size_t i = 0; i < sides.size();) {
    std::size_t j = i;
    while (j < sides.size() && sides[j].low == sides[i].low && sides[j].high == sides[i].high) ++j;
    const std::size_t count = j - i;
    if (count == 1) ++check.boundary_edges;
    if (count >= 3) ++check.non_manifold_edges;
    if (count == 2 && sides[i].forward == sides[i + 1].forward) {
      ++check.inconsistently_oriented_edges;
    }
    i = j;
  }

  // Non-manifold vertices: the corners at a vertex are joined when their triangles share an edge
  // through it; a manifold vertex has all its corners in one fan.
  struct Spoke {
    int center, other, corner;
  };
  std::vector<Spoke> spokes;
  spokes.reserve(topological.size() * 6);
  for (std::size_t i = 0; i < topological.size(); ++i) {
    const auto& tri = mesh.triangles[topological[i]];
    for (int k = 0; k < 3; ++k) {
      const int corner = static_cast<int>(i * 3 + k);
      spokes.push_back({tri[k], tri[(k + 1) % 3], corner});
      spokes.push_back({tri[k], tri[(k + 2) % 3], corner});
    }
  }
  std::sort(spokes.begin(), spokes.end(), [](const Spoke& x, const Spoke& y) {
    return std::tie(x.center, x.other, x.corner) < std::tie(y.center, y.other, y.corner);
  });
  UnionFind corners(topological.size() * 3);
  for (std::size_t i = 1; i < spokes.size(); ++i) {
    if (spokes[i].center == spokes[i - 1].center && spokes[i].other == spokes[i - 1].other) {
      corners.unite(spokes[i].corner, spokes[i - 1].corner);
    }
  }
  for (std::size_t i = 0; i < spokes.size();) {
    std::size_t j = i;
    std::size_t first_root = corners.find(spokes[i].corner);
    bool several_fans = false;
    while (j < spokes.size() && spokes[j].center == spokes[i].center) {
      if (corners.find(spokes[j].corner) != first_root) several_fans = true;
      ++j;
    }
    if (several_fans) ++check.non_manifold_vertices;
    i = j;
  }
  return check;
}

}  // namespace evbatch::mesh
