#include "evbatch/core/compatible_skeletons.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

#include "evbatch/core/skeletal_geodesics.h"

namespace evbatch {
namespace {

using EdgeKey = std::pair<int, int>;
using Signature = std::vector<int>;  // ascending kept-pair indices

EdgeKey edge_key(int u, int v) { return u < v ? EdgeKey{u, v} : EdgeKey{v, u}; }

// One skeleton with its matched nodes and a shortest-path tree from each of them.
struct Side {
  const SkeletonGraph* graph = nullptr;
  std::vector<int> match_of_node;  // node -> match index, -1 when unmatched
  std::vector<ShortestPathTree> trees;
};

Side make_side(const SkeletonGraph& graph, const std::vector<int>& matched_nodes,
               const char* name) {
  Side side;
  side.graph = &graph;
  side.match_of_node.assign(graph.node_count(), -1);
  for (std::size_t i = 0; i < matched_nodes.size(); ++i) {
    const int node = matched_nodes[i];
    if (node < 0 || node >= graph.node_count()) {
      throw std::invalid_argument(std::string("compatible_skeletons.h: match ") +
                                  std::to_string(i) + " names node " + std::to_string(node) +
                                  " of skeleton " + name + ", which has " +
                                  std::to_string(graph.node_count()) + " nodes");
    }
    if (side.match_of_node[node] != -1) {
      throw std::invalid_argument(
          std::string("compatible_skeletons.h: node ") + std::to_string(node) + " of skeleton " +
          name + " is matched twice (matches " + std::to_string(side.match_of_node[node]) +
          " and " + std::to_string(i) + ")");
    }
    side.match_of_node[node] = static_cast<int>(i);
  }
  const auto adjacency = graph.weighted_adjacency();
  for (const int node : matched_nodes) side.trees.push_back(shortest_path_tree(adjacency, node));
  return side;
}

// Nodes of the shortest path from match i's node to `target`; empty when unreachable.
std::vector<int> path_to(const Side& side, int i, int target) {
  const ShortestPathTree& tree = side.trees[i];
  std::vector<int> path;
  if (!std::isfinite(tree.distance[target])) return path;
  for (int v = target; v != -1; v = tree.predecessor[v]) path.push_back(v);
  std::reverse(path.begin(), path.end());
  return path;
}

bool interior_is_unmatched(const std::vector<int>& path, const std::vector<int>& match_of_node) {
  for (std::size_t k = 1; k + 1 < path.size(); ++k) {
    if (match_of_node[path[k]] != -1) return false;
  }
  return true;
}

double polyline_length(const SkeletonGraph& graph, const std::vector<int>& nodes) {
  double length = 0.0;
  for (std::size_t k = 1; k < nodes.size(); ++k) {
    length += (graph.nodes[nodes[k]].position - graph.nodes[nodes[k - 1]].position).norm();
  }
  return length;
}

struct Segment {
  std::vector<int> nodes;
  int owner = -1;  // lowest kept pair in the signature; the segment is oriented along its path
  int offset = 0;  // index of the first node along the owner's path
};

struct Segmentation {
  std::map<Signature, std::vector<Segment>> by_signature;  // segments in owner-path order
  int branching_nodes = 0;
};

// Step 3 on one side for the active kept pairs (ascending).
Segmentation segment_paths(const std::vector<std::vector<int>>& paths,
                           const std::vector<int>& active, const std::vector<int>& match_of_node) {
  std::map<EdgeKey, Signature> signature;
  for (const int k : active) {
    const auto& p = paths[k];
    for (std::size_t e = 1; e < p.size(); ++e) signature[edge_key(p[e - 1], p[e])].push_back(k);
  }
  std::map<int, int> union_degree;
  for (const auto& [edge, unused] : signature) {
    ++union_degree[edge.first];
    ++union_degree[edge.second];
  }
  Segmentation out;
  std::set<int> branching;
  for (const int k : active) {
    const auto& p = paths[k];
    std::size_t start = 0;
    for (std::size_t idx = 1; idx < p.size(); ++idx) {
      const int v = p[idx];
      bool is_break = idx + 1 == p.size() || match_of_node[v] != -1;
      if (!is_break) {
        const bool branches = union_degree[v] >= 3;
        const bool changes =
            signature[edge_key(p[idx - 1], v)] != signature[edge_key(v, p[idx + 1])];
        if (branches || changes) {
          is_break = true;
          branching.insert(v);
        }
      }
      if (!is_break) continue;
      const Signature& s = signature[edge_key(p[start], p[start + 1])];
      if (s.front() == k) {
        Segment segment;
        segment.nodes.assign(p.begin() + static_cast<std::ptrdiff_t>(start),
                             p.begin() + static_cast<std::ptrdiff_t>(idx) + 1);
        segment.owner = k;
        segment.offset = static_cast<int>(start);
        out.by_signature[s].push_back(std::move(segment));
      }
      start = idx;
    }
  }
  out.branching_nodes = static_cast<int>(branching.size());
  return out;
}

bool same_ends(const Segment& x, const Segment& y, const Side& a, const Side& b) {
  return a.match_of_node[x.nodes.front()] == b.match_of_node[y.nodes.front()] &&
         a.match_of_node[x.nodes.back()] == b.match_of_node[y.nodes.back()];
}

}  // namespace

CompatibleSkeletonsResult build_compatible_skeletons(
    const SkeletonGraph& a, const SkeletonGraph& b, const std::vector<std::pair<int, int>>& matches,
    const CompatibleSkeletonsOptions& options) {
  const auto start_time = std::chrono::steady_clock::now();
  a.validate();
  b.validate();
  std::vector<int> nodes_a, nodes_b;
  for (const auto& [na, nb] : matches) {
    nodes_a.push_back(na);
    nodes_b.push_back(nb);
  }
  const Side side_a = make_side(a, nodes_a, "A");
  const Side side_b = make_side(b, nodes_b, "B");

  CompatibleSkeletonsResult result;
  std::vector<std::vector<int>> paths_a, paths_b;
  std::vector<double> length_a, length_b;
  const int m = static_cast<int>(matches.size());
  for (int i = 0; i < m; ++i) {
    for (int j = i + 1; j < m; ++j) {
      std::vector<int> pa = path_to(side_a, i, nodes_a[j]);
      std::vector<int> pb = path_to(side_b, i, nodes_b[j]);
      if (pa.empty() || pb.empty()) {
        ++result.unreachable;
        continue;
      }
      const bool adjacent_a = interior_is_unmatched(pa, side_a.match_of_node);
      const bool adjacent_b = interior_is_unmatched(pb, side_b.match_of_node);
      if (adjacent_a && adjacent_b) {
        result.kept_pairs.emplace_back(i, j);
        length_a.push_back(polyline_length(a, pa));
        length_b.push_back(polyline_length(b, pb));
        paths_a.push_back(std::move(pa));
        paths_b.push_back(std::move(pb));
      } else if (adjacent_a) {
        ++result.adjacent_only_a;
      } else if (adjacent_b) {
        ++result.adjacent_only_b;
      }
    }
  }

  const int kept = static_cast<int>(result.kept_pairs.size());
  if (!options.split_overlaps) {
    for (int k = 0; k < kept; ++k) {
      CompatiblePath path;
      path.nodes_a = paths_a[k];
      path.nodes_b = paths_b[k];
      path.length_a = length_a[k];
      path.length_b = length_b[k];
      path.match_start = result.kept_pairs[k].first;
      path.match_end = result.kept_pairs[k].second;
      path.pairs = {k};
      result.paths.push_back(std::move(path));
    }
  } else {
    std::vector<int> active(kept);
    for (int k = 0; k < kept; ++k) active[k] = k;
    while (true) {
      const Segmentation seg_a = segment_paths(paths_a, active, side_a.match_of_node);
      const Segmentation seg_b = segment_paths(paths_b, active, side_b.match_of_node);
      std::set<int> conflicting;
      auto mark = [&](const Signature& s) { conflicting.insert(s.begin(), s.end()); };
      for (const auto& [s, list] : seg_a.by_signature) {
        const auto it = seg_b.by_signature.find(s);
        if (it == seg_b.by_signature.end() || it->second.size() != list.size()) {
          mark(s);
          continue;
        }
        for (std::size_t c = 0; c < list.size(); ++c) {
          if (!same_ends(list[c], it->second[c], side_a, side_b)) mark(s);
        }
      }
      for (const auto& [s, list] : seg_b.by_signature) {
        if (!seg_a.by_signature.count(s)) mark(s);
      }
      if (conflicting.empty()) {
        result.branching_nodes_a = seg_a.branching_nodes;
        result.branching_nodes_b = seg_b.branching_nodes;
        std::vector<std::tuple<int, int, CompatiblePath>> ordered;  // (owner, offset on A, path)
        for (const auto& [s, list] : seg_a.by_signature) {
          const auto& other = seg_b.by_signature.at(s);
          for (std::size_t c = 0; c < list.size(); ++c) {
            CompatiblePath path;
            path.nodes_a = list[c].nodes;
            path.nodes_b = other[c].nodes;
            path.length_a = polyline_length(a, path.nodes_a);
            path.length_b = polyline_length(b, path.nodes_b);
            path.match_start = side_a.match_of_node[path.nodes_a.front()];
            path.match_end = side_a.match_of_node[path.nodes_a.back()];
            path.pairs = s;
            ordered.emplace_back(list[c].owner, list[c].offset, std::move(path));
          }
        }
        // Order: by owner pair, then along its path.
        std::sort(ordered.begin(), ordered.end(), [](const auto& x, const auto& y) {
          return std::tie(std::get<0>(x), std::get<1>(x)) <
                 std::tie(std::get<0>(y), std::get<1>(y));
        });
        for (auto& entry : ordered) result.paths.push_back(std::move(std::get<2>(entry)));
        break;
      }
      // Drop the longest conflicting kept pair (ties: the lowest index) and segment again.
      int drop = -1;
      for (const int k : conflicting) {
        if (drop == -1 || length_a[k] + length_b[k] > length_a[drop] + length_b[drop]) drop = k;
      }
      result.dropped_pairs.push_back(drop);
      active.erase(std::find(active.begin(), active.end(), drop));
    }
  }
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return result;
}

}  // namespace evbatch
