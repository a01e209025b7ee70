#include "evbatch/core/voting.h"

#include <algorithm>
#include <chrono>
#include <stdexcept>

#include "evbatch/core/assignment_baseline.h"

namespace evbatch {

void VotingOptions::validate() const {
  if (min_votes < 0) throw std::invalid_argument("voting: min_votes must be >= 0");
}

VotingResult select_by_votes(const FeatureGraph& P, const FeatureGraph& Q,
                             const std::vector<std::int64_t>& votes, const VotingOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  options.validate();
  const int np = P.size(), nq = Q.size();
  if (votes.size() != static_cast<std::size_t>(np) * nq) {
    throw std::invalid_argument("select_by_votes: vote table must have |P| x |Q| entries");
  }
  struct Candidate {
    std::int64_t votes;
    int tie_class;  // 0 junction-junction, 1 mixed, 2 terminal-terminal
    int p, q;
  };
  std::vector<Candidate> candidates;
  const std::int64_t min_votes = std::max<std::int64_t>(1, options.min_votes);
  for (int p = 0; p < np; ++p) {
    for (int q = 0; q < nq; ++q) {
      const std::int64_t v = votes[static_cast<std::size_t>(p) * nq + q];
      if (v < min_votes) continue;
      const int tie_class = (P.is_junction(p) ? 0 : 1) + (Q.is_junction(q) ? 0 : 1);
      candidates.push_back({v, tie_class, p, q});
    }
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
    if (a.votes != b.votes) return a.votes > b.votes;
    if (a.tie_class != b.tie_class) return a.tie_class < b.tie_class;
    if (a.p != b.p) return a.p < b.p;
    return a.q < b.q;
  });

  VotingResult result;
  std::vector<char> used_p(np, 0), used_q(nq, 0), taken(candidates.size(), 0);
  std::vector<FeaturePair> chosen;
  const int limit = std::min(np, nq);
  // Takes candidate i when it passes the topology condition against the pairs chosen so far.
  auto try_take = [&](std::size_t i) {
    const Candidate& c = candidates[i];
    if (options.topology_check && !passes_topology_test(P, Q, chosen, {c.p, c.q})) {
      ++result.rejected_by_topology;
      return false;
    }
    taken[i] = 1;
    used_p[c.p] = used_q[c.q] = 1;
    chosen.push_back({c.p, c.q});
    result.pairs.push_back({c.p, c.q, c.votes});
    return true;
  };
  if (options.selection == SelectionRule::kAssignment && !candidates.empty()) {
    // Maximise total votes over 1-1 assignments; unvoted pairs cost more than any voted one.
    const bool transpose = np > nq;
    const int rows = transpose ? nq : np, cols = transpose ? np : nq;
    const double unvoted = static_cast<double>(candidates.front().votes) + 1.0;
    std::vector<std::vector<double>> cost(rows, std::vector<double>(cols, unvoted));
    for (const Candidate& c : candidates) {
      (transpose ? cost[c.q][c.p] : cost[c.p][c.q]) = -static_cast<double>(c.votes);
    }
    const std::vector<int> column = hungarian_assignment(cost);
    std::vector<char> assigned(static_cast<std::size_t>(np) * nq, 0);
    for (int r = 0; r < rows; ++r) {
      const int p = transpose ? column[r] : r, q = transpose ? r : column[r];
      assigned[static_cast<std::size_t>(p) * nq + q] = 1;
    }
    // Keep assigned pairs in vote order while they pass the topology condition.
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      if (assigned[static_cast<std::size_t>(candidates[i].p) * nq + candidates[i].q]) try_take(i);
    }
  }
  // Each round takes the highest-voted pair that satisfies both conditions; a pair rejected by
  // the topology condition is reconsidered in later rounds, since the chosen set has grown.
  while (static_cast<int>(chosen.size()) < limit) {
    bool added = false;
    for (std::size_t i = 0; i < candidates.size(); ++i) {
      const Candidate& c = candidates[i];
      if (taken[i] || used_p[c.p] || used_q[c.q]) continue;
      if (try_take(i)) {
        added = true;
        break;
      }
    }
    if (!added) break;
  }
  result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return result;
}

}  // namespace evbatch
