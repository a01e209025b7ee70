#include "evbatch/core/consensus_skeleton.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <tuple>

namespace evbatch {

void ConsensusSkeletonOptions::validate() const {
  if (!std::isfinite(match_radius) || !(match_radius > 0.0)) {
    throw std::invalid_argument("consensus_skeleton: match_radius must be finite and > 0");
  }
}

int feature_disagreement(const SkeletonGraph& a, const SkeletonGraph& b, double match_radius) {
  const FeatureNodes fa = find_feature_nodes(a);
  const FeatureNodes fb = find_feature_nodes(b);
  // Candidate partners: same kind, within the radius; closest first, ties by index.
  std::vector<std::tuple<double, int, int>> candidates;
  for (int i = 0; i < fa.size(); ++i) {
    for (int j = 0; j < fb.size(); ++j) {
      if (fa.kind[i] != fb.kind[j]) continue;
      const double d =
          (a.nodes[fa.skeletal_index[i]].position - b.nodes[fb.skeletal_index[j]].position).norm();
      if (d < match_radius) candidates.emplace_back(d, i, j);
    }
  }
  std::sort(candidates.begin(), candidates.end());
  std::vector<bool> used_a(fa.size(), false), used_b(fb.size(), false);
  int matched = 0;
  for (const auto& [d, i, j] : candidates) {
    if (used_a[i] || used_b[j]) continue;
    used_a[i] = used_b[j] = true;
    ++matched;
  }
  return fa.size() + fb.size() - 2 * matched;
}

ConsensusSkeletonResult consensus_skeleton(const std::vector<SkeletonGraph>& skeletons,
                                           const ConsensusSkeletonOptions& options) {
  options.validate();
  if (skeletons.empty()) throw std::invalid_argument("consensus_skeleton: no skeletons");
  const int n = static_cast<int>(skeletons.size());
  ConsensusSkeletonResult result;
  result.disagreement.assign(n, std::vector<int>(n, 0));
  result.total.assign(n, 0);
  for (int i = 0; i < n; ++i) {
    for (int j = i + 1; j < n; ++j) {
      const int d = feature_disagreement(skeletons[i], skeletons[j], options.match_radius);
      result.disagreement[i][j] = result.disagreement[j][i] = d;
    }
  }
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) result.total[i] += result.disagreement[i][j];
    if (result.chosen < 0 || result.total[i] < result.total[result.chosen]) result.chosen = i;
  }
  return result;
}

}  // namespace evbatch
