#include "evbatch/mesh/canonical_order.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace evbatch::mesh {
namespace {

using Key = std::array<double, 3>;

Key key(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

// splitmix64 (Steele, Lea and Flood 2014): advances `state` and returns its next output.
std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// A hash of the coordinates' bits (-0.0 counted as 0.0): equal positions hash alike, and the
// order it gives has no direction in space.
std::uint64_t position_hash(const Eigen::Vector3d& p) {
  std::uint64_t h = 0x9E3779B97F4A7C15ull;
  for (int k = 0; k < 3; ++k) {
    const double c = p[k] + 0.0;
    std::uint64_t bits = 0;
    std::memcpy(&bits, &c, sizeof bits);
    std::uint64_t state = h ^ bits;
    h = splitmix64(state);
  }
  return h;
}

}  // namespace

CanonicalOrder canonical_order(const TriangleMesh& input) {
  const std::size_t n = input.vertices.size();
  for (const auto& t : input.triangles) {
    for (int v : t) {
      if (v < 0 || static_cast<std::size_t>(v) >= n) {
        throw MeshError("<mesh>", "canonical_order: triangle vertex index " + std::to_string(v) +
                                      " out of range (" + std::to_string(n) + " vertices)");
      }
    }
  }
  CanonicalOrder result;
  std::vector<int>& order = result.input_vertex;
  order.resize(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<std::uint64_t> hash(n);
  for (std::size_t v = 0; v < n; ++v) hash[v] = position_hash(input.vertices[v]);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (hash[a] != hash[b]) return hash[a] < hash[b];
    return key(input.vertices[a]) < key(input.vertices[b]);
  });

  // Vertices at one position (SMAL_r's meshes have a few: lips and eyelids that touch) are told
  // apart by the sorted positions of their triangles' other corners, which do not depend on the
  // numbering either. Only those vertices get the list.
  std::vector<std::pair<std::size_t, std::size_t>> groups;  // [first, last) in `order`
  for (std::size_t first = 0; first < n;) {
    std::size_t last = first + 1;
    while (last < n && key(input.vertices[order[last]]) == key(input.vertices[order[first]])) {
      ++last;
    }
    if (last - first > 1) groups.emplace_back(first, last);
    first = last;
  }
  if (!groups.empty()) {
    std::vector<int> slot(n, -1);  // vertex -> its index in `ring`, or -1
    std::vector<std::vector<Key>> ring;
    for (const auto& [first, last] : groups) {
      for (std::size_t i = first; i < last; ++i) {
        slot[order[i]] = static_cast<int>(ring.size());
        ring.emplace_back();
      }
    }
    for (const auto& t : input.triangles) {
      for (int k = 0; k < 3; ++k) {
        if (slot[t[k]] < 0) continue;
        ring[slot[t[k]]].push_back(key(input.vertices[t[(k + 1) % 3]]));
        ring[slot[t[k]]].push_back(key(input.vertices[t[(k + 2) % 3]]));
      }
    }
    for (auto& r : ring) std::sort(r.begin(), r.end());
    for (const auto& [first, last] : groups) {
      std::stable_sort(order.begin() + static_cast<std::ptrdiff_t>(first),
                       order.begin() + static_cast<std::ptrdiff_t>(last),
                       [&](int a, int b) { return ring[slot[a]] < ring[slot[b]]; });
    }
  }

  std::vector<int> canonical_index(n);
  result.mesh.vertices.reserve(n);
  for (std::size_t c = 0; c < n; ++c) {
    canonical_index[order[c]] = static_cast<int>(c);
    result.mesh.vertices.push_back(input.vertices[order[c]]);
  }
  result.mesh.triangles.reserve(input.triangles.size());
  for (const auto& t : input.triangles) {
    std::array<int, 3> c = {canonical_index[t[0]], canonical_index[t[1]], canonical_index[t[2]]};
    std::rotate(c.begin(), std::min_element(c.begin(), c.end()), c.end());
    result.mesh.triangles.push_back(c);
  }
  std::sort(result.mesh.triangles.begin(), result.mesh.triangles.end());
  return result;
}

CanonicalOrder relisted(const CanonicalOrder& order, int listing) {
  if (listing < 1) throw std::invalid_argument("relisted: listing must be >= 1");
  std::uint64_t state = static_cast<std::uint64_t>(listing);
  auto below = [&state](std::size_t n) {  // uniform enough for a shuffle; n >= 1
    return static_cast<std::size_t>(splitmix64(state) % n);
  };
  const std::size_t n = order.mesh.vertices.size();
  std::vector<int> position(n);  // position[c]: where canonical vertex c goes
  std::iota(position.begin(), position.end(), 0);
  for (std::size_t i = n; i > 1; --i) std::swap(position[i - 1], position[below(i)]);
  CanonicalOrder result;
  result.mesh.vertices.resize(n);
  result.input_vertex.resize(n);
  for (std::size_t c = 0; c < n; ++c) {
    result.mesh.vertices[position[c]] = order.mesh.vertices[c];
    result.input_vertex[position[c]] = order.input_vertex[c];
  }
  result.mesh.triangles.reserve(order.mesh.triangles.size());
  for (const auto& t : order.mesh.triangles) {
    std::array<int, 3> u = {position[t[0]], position[t[1]], position[t[2]]};
    std::rotate(u.begin(), u.begin() + static_cast<std::ptrdiff_t>(below(3)), u.end());
    result.mesh.triangles.push_back(u);
  }
  auto& triangles = result.mesh.triangles;
  for (std::size_t i = triangles.size(); i > 1; --i) std::swap(triangles[i - 1], triangles[below(i)]);
  return result;
}

}  // namespace evbatch::mesh
