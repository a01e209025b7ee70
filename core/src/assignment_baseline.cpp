#include "evbatch/core/assignment_baseline.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "evbatch/core/pruning_tests.h"

namespace evbatch {

std::vector<int> hungarian_assignment(const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(cost.size());
  if (n == 0) return {};
  const int m = static_cast<int>(cost[0].size());
  if (m < n) throw std::invalid_argument("hungarian_assignment: more rows than columns");
  const double inf = std::numeric_limits<double>::infinity();
  // Potentials u (rows), v (columns); way[j] = previous column on the augmenting path.
  std::vector<double> u(n + 1, 0.0), v(m + 1, 0.0);
  std::vector<int> match(m + 1, 0), way(m + 1, 0);
  for (int i = 1; i <= n; ++i) {
    match[0] = i;
    int j0 = 0;
    std::vector<double> min_to(m + 1, inf);
    std::vector<char> used(m + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = match[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[j]) continue;
        const double reduced = cost[i0 - 1][j - 1] - u[i0] - v[j];
        if (reduced < min_to[j]) {
          min_to[j] = reduced;
          way[j] = j0;
        }
        if (min_to[j] < delta) {
          delta = min_to[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[j]) {
          u[match[j]] += delta;
          v[j] -= delta;
        } else {
          min_to[j] -= delta;
        }
      }
      j0 = j1;
    } while (match[j0] != 0);
    do {
      const int j1 = way[j0];
      match[j0] = match[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  std::vector<int> column_of(n, -1);
  for (int j = 1; j <= m; ++j) {
    if (match[j] != 0) column_of[match[j] - 1] = j - 1;
  }
  return column_of;
}

void AssignmentBaselineOptions::validate() const {
  for (const auto& [name, value] : {std::pair<const char*, double>{"radius_weight", radius_weight},
                                    {"profile_weight", profile_weight},
                                    {"epsilon_c", epsilon_c}}) {
    if (!(std::isfinite(value) && value >= 0.0)) {
      throw std::invalid_argument(std::string("assignment: ") + name + " must be finite and >= 0");
    }
  }
}

AssignmentBaselineResult assignment_baseline(const FeatureGraph& P, const FeatureGraph& Q,
                                             const AssignmentBaselineOptions& options) {
  options.validate();
  P.validate();
  Q.validate();
  const int np = P.size(), nq = Q.size();
  auto max_radius = [](const FeatureGraph& g) {
    return std::max(1e-300, *std::max_element(g.radius.begin(), g.radius.end()));
  };
  const double rp = max_radius(P), rq = max_radius(Q);
  auto profile = [](const FeatureGraph& g, int f) {
    std::vector<double> lengths;
    for (int o = 0; o < g.size(); ++o) {
      if (o != f) lengths.push_back(g.path_length(f, o));
    }
    std::sort(lengths.begin(), lengths.end());
    return lengths;
  };
  std::vector<std::vector<double>> profiles_p(np), profiles_q(nq);
  for (int p = 0; p < np; ++p) profiles_p[p] = profile(P, p);
  for (int q = 0; q < nq; ++q) profiles_q[q] = profile(Q, q);
  // A large finite cost for forbidden pairs keeps the assignment well defined; such pairs are
  // dropped from the output afterwards.
  constexpr double kForbidden = 1e6;
  const bool transpose = np > nq;  // the solver needs rows <= columns
  const int rows = transpose ? nq : np, cols = transpose ? np : nq;
  std::vector<std::vector<double>> cost(rows, std::vector<double>(cols, kForbidden));
  std::vector<std::vector<char>> allowed(np, std::vector<char>(nq, 0));
  for (int p = 0; p < np; ++p) {
    for (int q = 0; q < nq; ++q) {
      const bool same_kind = P.is_junction(p) == Q.is_junction(q);
      if (!same_kind && !options.allow_mixed_pairs) continue;
      if (!passes_centricity_test(P, Q, {p, q}, options.epsilon_c)) continue;
      const auto& a = profiles_p[p];
      const auto& b = profiles_q[q];
      const std::size_t k = std::min(a.size(), b.size());
      double profile_difference = 0.0;
      for (std::size_t i = 0; i < k; ++i) profile_difference += std::abs(a[i] - b[i]);
      if (k > 0) profile_difference /= static_cast<double>(k);
      const double c = relative_difference(P.centricity[p], Q.centricity[q]) +
                       options.radius_weight *
                           relative_difference(P.radius[p] / rp, Q.radius[q] / rq) +
                       options.profile_weight * profile_difference;
      allowed[p][q] = 1;
      (transpose ? cost[q][p] : cost[p][q]) = c;
    }
  }
  const std::vector<int> assignment = hungarian_assignment(cost);
  AssignmentBaselineResult result;
  for (int r = 0; r < rows; ++r) {
    const int c = assignment[r];
    const int p = transpose ? c : r, q = transpose ? r : c;
    if (!allowed[p][q]) continue;
    result.pairs.push_back({p, q, 0});
    result.total_cost += transpose ? cost[q][p] : cost[p][q];
  }
  std::sort(result.pairs.begin(), result.pairs.end(),
            [](const MatchedPair& a, const MatchedPair& b) { return a.p < b.p; });
  return result;
}

}  // namespace evbatch
