#include "evbatch/core/simplify_skeleton.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <tuple>

namespace evbatch {
namespace {

// Mutable graph: dead nodes stay in place so indices never shift until the final compaction.
struct WorkGraph {
  std::vector<SkeletonNode> nodes;
  std::vector<std::set<int>> neighbors;  // ordered sets: deterministic iteration
  std::vector<std::vector<int>> vertices;
  std::vector<bool> alive;

  [[nodiscard]] int degree(int v) const { return static_cast<int>(neighbors[v].size()); }
  [[nodiscard]] double length(int a, int b) const {
    return (nodes[a].position - nodes[b].position).norm();
  }
  // Moves `from`'s vertices and neighbours onto `into` and kills `from`.
  void absorb(int into, int from) {
    vertices[into].insert(vertices[into].end(), vertices[from].begin(), vertices[from].end());
    vertices[from].clear();
    for (int w : neighbors[from]) {
      neighbors[w].erase(from);
      if (w != into) {
        neighbors[w].insert(into);
        neighbors[into].insert(w);
      }
    }
    neighbors[from].clear();
    neighbors[into].erase(from);
    alive[from] = false;
  }
};

// A path from `start` through degree-2 nodes to the first node of another degree.
struct Chain {
  std::vector<int> interior;  // degree-2 nodes strictly between start and end
  int end = -1;
  double length = 0.0;
};

Chain walk(const WorkGraph& g, int start, int first) {
  Chain chain;
  int previous = start;
  int current = first;
  chain.length = g.length(start, first);
  while (g.degree(current) == 2 && current != start) {
    chain.interior.push_back(current);
    const auto it = g.neighbors[current].begin();
    const int next = (*it != previous) ? *it : *std::next(it);
    chain.length += g.length(current, next);
    previous = current;
    current = next;
  }
  chain.end = current;
  return chain;
}

void count_features(const SkeletonGraph& graph, int* junctions, int* terminals) {
  const FeatureNodes features = find_feature_nodes(graph);
  *junctions = features.junction_count;
  *terminals = features.size() - features.junction_count;
}

// The nodes of a cycle of the alive graph in order (the last one joined to the first), empty when
// there is none: the first non-tree edge of a breadth-first spanning forest grown from the lowest
// alive index closes it. Edges in `ignored` (pairs, smaller index first) are not walked.
std::vector<int> find_cycle(const WorkGraph& g, const std::set<std::pair<int, int>>& ignored) {
  const int n = static_cast<int>(g.nodes.size());
  constexpr int kUnseen = -2;
  std::vector<int> parent(n, kUnseen), depth(n, 0);
  for (int root = 0; root < n; ++root) {
    if (!g.alive[root] || parent[root] != kUnseen) continue;
    parent[root] = -1;
    std::vector<int> queue{root};
    for (std::size_t k = 0; k < queue.size(); ++k) {
      const int v = queue[k];
      for (int w : g.neighbors[v]) {
        if (w == parent[v] || ignored.count({std::min(v, w), std::max(v, w)}) > 0) continue;
        if (parent[w] == kUnseen) {
          parent[w] = v;
          depth[w] = depth[v] + 1;
          queue.push_back(w);
          continue;
        }
        // v-w closes the cycle v ... common ancestor ... w.
        std::vector<int> from_v{v}, from_w{w};
        int a = v, b = w;
        while (a != b) {
          if (depth[a] >= depth[b]) {
            a = parent[a];
            from_v.push_back(a);
          } else {
            b = parent[b];
            from_w.push_back(b);
          }
        }
        from_w.pop_back();  // the common ancestor, already last in from_v
        from_v.insert(from_v.end(), from_w.rbegin(), from_w.rend());
        return from_v;
      }
    }
  }
  return {};
}

// Removes the thinnest chain of `cycle` (find_cycle's order, at least two nodes of degree >= 3):
// see SimplifySkeletonOptions::break_cycles.
void break_cycle(WorkGraph& g, std::vector<int> cycle) {
  std::rotate(cycle.begin(),
              std::find_if(cycle.begin(), cycle.end(), [&](int v) { return g.degree(v) >= 3; }),
              cycle.end());
  cycle.push_back(cycle.front());  // the walk below ends back at the start
  struct CycleChain {
    int start = -1, end = -1;
    std::vector<int> interior;  // degree-2 nodes, start to end
    double thinnest = std::numeric_limits<double>::infinity();  // smallest radius on it
  };
  std::vector<CycleChain> chains;
  for (std::size_t i = 0; i + 1 < cycle.size();) {
    CycleChain chain;
    chain.start = cycle[i];
    std::size_t k = i + 1;
    for (; g.degree(cycle[k]) == 2; ++k) {
      chain.interior.push_back(cycle[k]);
      chain.thinnest = std::min(chain.thinnest, g.nodes[cycle[k]].radius);
    }
    chain.end = cycle[k];
    if (chain.interior.empty()) {  // one edge: as thin as its thinner end
      chain.thinnest = std::min(g.nodes[chain.start].radius, g.nodes[chain.end].radius);
    }
    chains.push_back(std::move(chain));
    i = k;
  }
  const CycleChain& chain = *std::min_element(
      chains.begin(), chains.end(),
      [](const CycleChain& a, const CycleChain& b) { return a.thinnest < b.thinnest; });
  const std::vector<int>& interior = chain.interior;
  const int half = static_cast<int>(interior.size()) / 2;
  // Cut at the middle (the edge after the first half), then fold each half into its end.
  const int before_cut = half == 0 ? chain.start : interior[half - 1];
  const int after_cut = interior.empty() ? chain.end : interior[half];
  g.neighbors[before_cut].erase(after_cut);
  g.neighbors[after_cut].erase(before_cut);
  for (int k = 0; k < half; ++k) g.absorb(chain.start, interior[k]);
  for (int k = static_cast<int>(interior.size()) - 1; k >= half; --k) {
    g.absorb(chain.end, interior[k]);
  }
}

// Breaks every cycle through two or more nodes of degree >= 3; returns how many.
int break_cycles(WorkGraph& g) {
  int broken = 0;
  std::set<std::pair<int, int>> loops;  // closing edges of cycles left alone
  for (std::vector<int> cycle = find_cycle(g, loops); !cycle.empty();
       cycle = find_cycle(g, loops)) {
    const auto branching = std::count_if(cycle.begin(), cycle.end(),
                                         [&](int v) { return g.degree(v) >= 3; });
    if (branching < 2) {
      loops.insert({std::min(cycle.front(), cycle.back()), std::max(cycle.front(), cycle.back())});
      continue;
    }
    break_cycle(g, std::move(cycle));
    ++broken;
  }
  return broken;
}

// Shortest terminal branch that should go; false when none.
bool find_prunable_branch(const WorkGraph& g, double ratio, int* terminal, Chain* branch) {
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (int t = 0; t < static_cast<int>(g.nodes.size()); ++t) {
    if (!g.alive[t] || g.degree(t) != 1) continue;
    Chain chain = walk(g, t, *g.neighbors[t].begin());
    if (g.degree(chain.end) < 3) continue;  // the component is a path: nothing to prune
    if (chain.length < ratio * g.nodes[chain.end].radius && chain.length < best) {
      best = chain.length;
      *terminal = t;
      *branch = std::move(chain);
      found = true;
    }
  }
  return found;
}

// Shorter branch of the closest pair of sibling terminals (same junction); false when none.
bool find_sibling_branch(const WorkGraph& g, double ratio, int* terminal, Chain* branch) {
  std::vector<std::vector<std::pair<int, Chain>>> branches_at(g.nodes.size());
  for (int t = 0; t < static_cast<int>(g.nodes.size()); ++t) {
    if (!g.alive[t] || g.degree(t) != 1) continue;
    Chain chain = walk(g, t, *g.neighbors[t].begin());
    if (g.degree(chain.end) < 3) continue;
    branches_at[chain.end].emplace_back(t, std::move(chain));
  }
  double best = std::numeric_limits<double>::infinity();
  bool found = false;
  for (int j = 0; j < static_cast<int>(g.nodes.size()); ++j) {
    const auto& list = branches_at[j];
    for (std::size_t a = 0; a < list.size(); ++a) {
      for (std::size_t b = a + 1; b < list.size(); ++b) {
        const double gap =
            (g.nodes[list[a].first].position - g.nodes[list[b].first].position).norm();
        if (gap >= ratio * g.nodes[j].radius || gap >= best) continue;
        best = gap;
        const auto& shorter = list[a].second.length <= list[b].second.length ? list[a] : list[b];
        *terminal = shorter.first;
        *branch = shorter.second;
        found = true;
      }
    }
  }
  return found;
}

// Total skeletal length of the alive graph.
double total_length(const WorkGraph& g) {
  double total = 0.0;  // every alive edge once
  for (int v = 0; v < static_cast<int>(g.nodes.size()); ++v) {
    if (!g.alive[v]) continue;
    for (int w : g.neighbors[v]) total += w > v ? g.length(v, w) : 0.0;
  }
  return total;
}

// Terminal branches at junction `x` other than the one through `path_first`.
int terminal_branches(const WorkGraph& g, int x, int path_first) {
  int count = 0;
  for (int first : g.neighbors[x]) {
    if (first == path_first) continue;
    if (g.degree(walk(g, x, first).end) == 1) ++count;
  }
  return count;
}

// Skeletal length of the part reachable from `x` without stepping onto `blocked` (the path's
// first node): every edge between two reached nodes, once.
double side_length(const WorkGraph& g, int x, int blocked) {
  std::vector<char> reached(g.nodes.size(), 0);
  reached[x] = 1;
  std::vector<int> stack{x}, side;
  while (!stack.empty()) {
    const int v = stack.back();
    stack.pop_back();
    side.push_back(v);
    for (int w : g.neighbors[v]) {
      if (w == blocked || reached[w]) continue;
      reached[w] = 1;
      stack.push_back(w);
    }
  }
  double length = 0.0;
  for (int v : side) {
    for (int w : g.neighbors[v]) length += (w > v && reached[w]) ? g.length(v, w) : 0.0;
  }
  return length;
}

// The path j ... e (its first node after j: j_first, before e: e_first) joins two girdles: each
// end carries two terminal branches and each side of the path holds `share` of `total`.
bool is_girdle_pair(const WorkGraph& g, int j, int e, int j_first, int e_first, double share,
                    double total) {
  if (!(share > 0.0)) return false;
  if (terminal_branches(g, j, j_first) < 2 || terminal_branches(g, e, e_first) < 2) return false;
  return side_length(g, j, j_first) >= share * total && side_length(g, e, e_first) >= share * total;
}

// Junction-to-junction paths under the merge bound, in scan order, each with the junction it
// starts from: those that join two girdles when `girdles`, the others otherwise.
std::vector<std::pair<int, Chain>> mergeable_paths(const WorkGraph& g,
                                                   const SimplifySkeletonOptions& options,
                                                   bool girdles) {
  std::vector<std::pair<int, Chain>> paths;
  const double total = total_length(g);
  for (int j = 0; j < static_cast<int>(g.nodes.size()); ++j) {
    if (!g.alive[j] || g.degree(j) < 3) continue;
    for (int first : g.neighbors[j]) {
      Chain chain = walk(g, j, first);
      const int e = chain.end;
      if (e == j || e < j || g.degree(e) < 3) continue;  // loops, each pair once, junctions only
      const double local_radius = std::max(g.nodes[j].radius, g.nodes[e].radius);
      if (!(chain.length < options.merge_ratio * local_radius)) continue;
      const int e_first = chain.interior.empty() ? j : chain.interior.back();
      if (is_girdle_pair(g, j, e, first, e_first, options.girdle_share, total) != girdles) continue;
      paths.emplace_back(j, std::move(chain));
    }
  }
  return paths;
}

// Shortest junction-to-junction path that should collapse (ties: scan order); false when none.
bool find_mergeable_pair(const WorkGraph& g, const SimplifySkeletonOptions& options, int* junction,
                         Chain* path) {
  std::vector<std::pair<int, Chain>> paths = mergeable_paths(g, options, /*girdles=*/false);
  const auto shortest =
      std::min_element(paths.begin(), paths.end(), [](const auto& a, const auto& b) {
        return a.second.length < b.second.length;
      });
  if (shortest == paths.end()) return false;
  *junction = shortest->first;
  *path = std::move(shortest->second);
  return true;
}

// A pendant tip cluster beyond junction `j` through its neighbour `first`.
struct TipCluster {
  int junction = -1;           // where the stem starts
  int root = -1;               // the subtree's first junction (the stem's end)
  std::vector<int> nodes;      // every node of the subtree beyond `junction`, breadth-first
  std::vector<int> parent;     // per graph node: its parent towards `junction` (-1 outside)
  std::vector<int> keep_path;  // root ... farthest tip: the branch that stays
  double ratio = 0.0;          // reach beyond the root / stem length
};

// The smallest-ratio cluster that should collapse; false when none.
bool find_tip_cluster(const WorkGraph& g, double ratio_bound, TipCluster* best_cluster) {
  const int n = static_cast<int>(g.nodes.size());
  const double skeleton_length = total_length(g);
  bool found = false;
  for (int j = 0; j < n; ++j) {
    if (!g.alive[j] || g.degree(j) < 3) continue;
    for (int first : g.neighbors[j]) {
      const Chain stem = walk(g, j, first);
      const int root = stem.end;
      if (root == j || g.degree(root) < 3 || !(stem.length > 0.0)) continue;
      // The subtree beyond j: tree distances from j; a way back to j means a cycle.
      std::vector<double> distance(n, -1.0);
      std::vector<int> parent(n, -1), order;
      distance[j] = 0.0;
      distance[first] = g.length(j, first);
      parent[first] = j;
      order.push_back(first);
      bool cycle = false;
      for (std::size_t k = 0; k < order.size() && !cycle; ++k) {
        const int v = order[k];
        for (int w : g.neighbors[v]) {
          if (w == parent[v]) continue;
          if (distance[w] >= 0.0) {
            cycle = true;
            break;
          }
          distance[w] = distance[v] + g.length(v, w);
          parent[w] = v;
          order.push_back(w);
        }
      }
      if (cycle) continue;
      int terminals = 0, farthest = -1;
      double subtree_length = 0.0;  // the stem and everything beyond it
      for (int v : order) {
        subtree_length += g.length(parent[v], v);
        if (g.degree(v) != 1) continue;
        ++terminals;
        if (farthest < 0 || distance[v] > distance[farthest]) farthest = v;
      }
      // Pendant: the smaller side of the skeleton by length (a five-fingered hand has more
      // tips than the rest of a body, never more skeleton).
      if (terminals < 2 || !(subtree_length < skeleton_length - subtree_length)) continue;
      const double ratio = (distance[farthest] - distance[root]) / stem.length;
      if (ratio >= ratio_bound || (found && ratio >= best_cluster->ratio)) continue;
      TipCluster cluster;
      cluster.junction = j;
      cluster.root = root;
      cluster.nodes = order;
      cluster.parent = parent;
      for (int v = farthest; v != root; v = parent[v]) cluster.keep_path.push_back(v);
      cluster.keep_path.push_back(root);
      cluster.ratio = ratio;
      *best_cluster = std::move(cluster);
      found = true;
    }
  }
  return found;
}

}  // namespace

void SimplifySkeletonOptions::validate() const {
  for (const auto& [value, name] : {std::pair{prune_ratio, "prune_ratio"}, std::pair{merge_ratio, "merge_ratio"},
                                    std::pair{sibling_ratio, "sibling_ratio"},
                                    std::pair{cluster_ratio, "cluster_ratio"}}) {
    if (!std::isfinite(value) || value < 0.0) {
      throw std::invalid_argument(std::string("simplify_skeleton: ") + name + " must be finite and >= 0");
    }
  }
  if (!(girdle_share >= 0.0 && girdle_share <= 0.5)) {
    throw std::invalid_argument("simplify_skeleton: girdle_share must be in [0, 0.5]");
  }
  if (max_operations < 0) throw std::invalid_argument("simplify_skeleton: max_operations must be >= 0");
}

SimplifySkeletonResult simplify_skeleton(const SkeletonGraph& graph,
                                         const SimplifySkeletonOptions& options) {
  graph.validate();
  options.validate();
  SimplifySkeletonResult result;
  count_features(graph, &result.junctions_before, &result.terminals_before);
  const int n = graph.node_count();

  WorkGraph g;
  g.nodes = graph.nodes;
  g.neighbors.assign(n, {});
  for (const auto& [a, b] : graph.edges) {
    g.neighbors[a].insert(b);
    g.neighbors[b].insert(a);
  }
  g.vertices = graph.node_vertices;
  g.vertices.resize(n);
  g.alive.assign(n, true);

  // 1. Largest component; vertices of dropped nodes go to the nearest kept node.
  const std::vector<int> label = connected_components(graph, &result.components_before);
  if (options.keep_largest_component && result.components_before > 1) {
    std::vector<int> size(result.components_before, 0);
    for (int l : label) ++size[l];
    const int keep = static_cast<int>(std::max_element(size.begin(), size.end()) - size.begin());
    for (int v = 0; v < n; ++v) {
      if (label[v] == keep) continue;
      int nearest = -1;
      double best = std::numeric_limits<double>::infinity();
      for (int w = 0; w < n; ++w) {
        if (label[w] != keep) continue;
        const double d = (g.nodes[w].position - g.nodes[v].position).squaredNorm();
        if (d < best) {
          best = d;
          nearest = w;
        }
      }
      g.vertices[nearest].insert(g.vertices[nearest].end(), g.vertices[v].begin(),
                                 g.vertices[v].end());
      g.vertices[v].clear();
      g.neighbors[v].clear();
      g.alive[v] = false;
      ++result.nodes_dropped_with_components;
    }
  }

  // 2. Break the cycles between parts.
  if (options.break_cycles) result.cycles_broken = break_cycles(g);

  // 3. Alternate: prune the shortest spurious branch, else merge the closest junction pair.
  for (int operation = 0; operation < options.max_operations; ++operation) {
    int terminal = -1;
    Chain chain;
    if (options.prune_ratio > 0.0 &&
        find_prunable_branch(g, options.prune_ratio, &terminal, &chain)) {
      // The branch's nodes (and their mesh vertices) fold into the junction it hangs from.
      g.absorb(chain.end, terminal);
      for (int v : chain.interior) g.absorb(chain.end, v);
      ++result.branches_pruned;
      result.nodes_pruned += 1 + static_cast<int>(chain.interior.size());
      continue;
    }
    int junction = -1;
    if (options.merge_ratio > 0.0 &&
        find_mergeable_pair(g, options, &junction, &chain)) {
      // Keep the more central (larger radius) junction: its position and radius stay exact.
      const int other = chain.end;
      const bool keep_other = g.nodes[other].radius > g.nodes[junction].radius;
      const int representative = keep_other ? other : junction;
      g.absorb(representative, keep_other ? junction : other);
      for (int v : chain.interior) g.absorb(representative, v);
      ++result.junctions_merged;
      continue;
    }
    if (options.sibling_ratio > 0.0 &&
        find_sibling_branch(g, options.sibling_ratio, &terminal, &chain)) {
      g.absorb(chain.end, terminal);
      for (int v : chain.interior) g.absorb(chain.end, v);
      ++result.branches_pruned;
      ++result.sibling_branches_pruned;
      result.nodes_pruned += 1 + static_cast<int>(chain.interior.size());
      continue;
    }
    TipCluster cluster;
    if (options.cluster_ratio > 0.0 && find_tip_cluster(g, options.cluster_ratio, &cluster)) {
      // Every node beyond the root and off the kept branch folds into its nearest kept
      // ancestor (breadth-first, so that ancestor already touches it when it is absorbed).
      const std::set<int> keep(cluster.keep_path.begin(), cluster.keep_path.end());
      std::vector<int> into(g.nodes.size(), -1);
      bool beyond_root = false;
      for (int v : cluster.nodes) {
        if (v == cluster.root) beyond_root = true;
        if (!beyond_root || keep.count(v)) continue;
        const int up = cluster.parent[v];
        into[v] = keep.count(up) ? up : into[up];
        g.absorb(into[v], v);
      }
      ++result.clusters_collapsed;
      continue;
    }
    break;
  }

  if (options.merge_ratio > 0.0) {
    result.girdle_pairs_kept =
        static_cast<int>(mergeable_paths(g, options, /*girdles=*/true).size());
  }

  // 4. Compact in input order.
  std::vector<int> new_index(n, -1);
  for (int v = 0; v < n; ++v) {
    if (!g.alive[v]) continue;
    new_index[v] = static_cast<int>(result.source_node.size());
    result.source_node.push_back(v);
  }
  SkeletonGraph& out = result.skeleton;
  const bool had_vertices = !graph.node_vertices.empty();
  for (int v : result.source_node) {
    out.nodes.push_back(g.nodes[v]);
    if (had_vertices) {
      std::vector<int> list = g.vertices[v];
      std::sort(list.begin(), list.end());
      out.node_vertices.push_back(std::move(list));
    }
    for (int w : g.neighbors[v]) {
      if (v < w) out.edges.emplace_back(new_index[v], new_index[w]);
    }
  }
  std::sort(out.edges.begin(), out.edges.end());
  count_features(out, &result.junctions_after, &result.terminals_after);
  return result;
}

}  // namespace evbatch
