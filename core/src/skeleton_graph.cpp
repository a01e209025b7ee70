#include "evbatch/core/skeleton_graph.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace evbatch {

std::vector<int> SkeletonGraph::degrees() const {
  std::vector<int> degree(nodes.size(), 0);
  for (const auto& [a, b] : edges) {
    ++degree[a];
    ++degree[b];
  }
  return degree;
}

std::vector<std::vector<std::pair<int, double>>> SkeletonGraph::weighted_adjacency() const {
  std::vector<std::vector<std::pair<int, double>>> adjacency(nodes.size());
  for (const auto& [a, b] : edges) {
    const double length = (nodes[a].position - nodes[b].position).norm();
    adjacency[a].emplace_back(b, length);
    adjacency[b].emplace_back(a, length);
  }
  return adjacency;
}

void SkeletonGraph::validate() const {
  const int n = node_count();
  for (int i = 0; i < n; ++i) {
    if (!nodes[i].position.allFinite()) {
      throw std::invalid_argument("skeleton node " + std::to_string(i) + " has a non-finite position");
    }
    if (!std::isfinite(nodes[i].radius) || nodes[i].radius < 0.0) {
      throw std::invalid_argument("skeleton node " + std::to_string(i) +
                                  " has a negative or non-finite radius");
    }
  }
  for (std::size_t e = 0; e < edges.size(); ++e) {
    const auto [a, b] = edges[e];
    if (a < 0 || b < 0 || a >= n || b >= n) {
      throw std::invalid_argument("skeleton edge " + std::to_string(e) + " has a node out of range");
    }
    if (a == b) throw std::invalid_argument("skeleton edge " + std::to_string(e) + " is a self loop");
  }
  if (!node_vertices.empty() && node_vertices.size() != nodes.size()) {
    throw std::invalid_argument("skeleton node_vertices has " + std::to_string(node_vertices.size()) +
                                " entries for " + std::to_string(n) + " nodes");
  }
}

FeatureNodes find_feature_nodes(const SkeletonGraph& graph) {
  const std::vector<int> degree = graph.degrees();
  FeatureNodes features;
  for (int i = 0; i < graph.node_count(); ++i) {
    if (degree[i] >= 3) {
      features.skeletal_index.push_back(i);
      features.kind.push_back(FeatureKind::kJunction);
    }
  }
  features.junction_count = features.size();
  for (int i = 0; i < graph.node_count(); ++i) {
    if (degree[i] == 1) {
      features.skeletal_index.push_back(i);
      features.kind.push_back(FeatureKind::kTerminal);
    }
  }
  return features;
}

std::vector<int> connected_components(const SkeletonGraph& graph, int* count) {
  const int n = graph.node_count();
  std::vector<std::vector<int>> adjacency(n);
  for (const auto& [a, b] : graph.edges) {
    adjacency[a].push_back(b);
    adjacency[b].push_back(a);
  }
  std::vector<int> label(n, -1);
  int next = 0;
  std::vector<int> stack;
  for (int seed = 0; seed < n; ++seed) {
    if (label[seed] >= 0) continue;
    label[seed] = next;
    stack.push_back(seed);
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int w : adjacency[v]) {
        if (label[w] < 0) {
          label[w] = next;
          stack.push_back(w);
        }
      }
    }
    ++next;
  }
  if (count != nullptr) *count = next;
  return label;
}

}  // namespace evbatch
