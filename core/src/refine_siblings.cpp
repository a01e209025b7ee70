#include "evbatch/core/refine_siblings.h"

#include <Eigen/Dense>
#include <algorithm>
#include <functional>
#include <limits>
#include <stdexcept>

namespace evbatch {
namespace {

// The junction nearest to terminal t by skeletal geodesic (ties: the lower index), among those
// `allowed` marks when given, or -1.
int nearest_junction(const FeatureGraph& g, int t, const std::vector<char>* allowed = nullptr) {
  int best = -1;
  double best_length = std::numeric_limits<double>::infinity();
  for (int j = 0; j < g.junction_count; ++j) {
    if (allowed != nullptr && !(*allowed)[j]) continue;
    if (g.path_length(t, j) < best_length) {
      best_length = g.path_length(t, j);
      best = j;
    }
  }
  return best;
}

// The rotation R (det +1) minimising sum ||R (p_i - c_p) - (q_i - c_q)||^2 (Kabsch).
Eigen::Matrix3d aligning_rotation(const Eigen::Matrix3Xd& xp, const Eigen::Matrix3Xd& xq,
                                  const std::vector<MatchedPair>& pairs) {
  Eigen::Vector3d cp = Eigen::Vector3d::Zero(), cq = Eigen::Vector3d::Zero();
  for (const MatchedPair& m : pairs) {
    cp += xp.col(m.p);
    cq += xq.col(m.q);
  }
  cp /= static_cast<double>(pairs.size());
  cq /= static_cast<double>(pairs.size());
  Eigen::Matrix3d cross = Eigen::Matrix3d::Zero();
  for (const MatchedPair& m : pairs) cross += (xq.col(m.q) - cq) * (xp.col(m.p) - cp).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cross, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) d(2, 2) = -1.0;
  return svd.matrixU() * d * svd.matrixV().transpose();
}

struct Group {
  std::vector<int> p_nodes;  // terminals of P free to take part
  std::vector<int> q_nodes;
  std::vector<int> slots;  // indices into the pairs list of the group's current pairs
};

// Exhaustive search for the cheapest injective matching of exactly `count` P nodes. Cost of a
// matching = sum of its cells' cost plus, when `pairwise` is given, pairwise(r, c, r2, c2) for each
// two of its pairs (r, c), (r2, c2) with r2 < r. All terms must be non-negative (partial sums then
// never decrease, so a partial sum above the best prunes).
class GroupSearch {
 public:
  using Pairwise = std::function<double(int, int, int, int)>;
  GroupSearch(const Eigen::MatrixXd& cost, const std::vector<std::vector<bool>>& allowed, int count,
              Pairwise pairwise = nullptr)
      : cost_(cost),
        allowed_(allowed),
        count_(count),
        pairwise_(std::move(pairwise)),
        used_(cost.cols(), false),
        current_(cost.rows(), -1) {}

  double run() {
    visit(0, 0, 0.0);
    return best_cost_;
  }
  const std::vector<int>& best() const { return best_; }

  // The same cost for a given matching (row -> column or -1), summed in the search's order.
  double cost_of(const std::vector<int>& matching) const {
    double total = 0.0;
    for (int r = 0; r < static_cast<int>(matching.size()); ++r) {
      if (matching[r] >= 0) {
        total = total + cost_(r, matching[r]) + pairwise_cost(matching, r, matching[r]);
      }
    }
    return total;
  }

 private:
  double pairwise_cost(const std::vector<int>& matching, int row, int col) const {
    if (!pairwise_) return 0.0;
    double total = 0.0;
    for (int r2 = 0; r2 < row; ++r2) {
      if (matching[r2] >= 0) total += pairwise_(row, col, r2, matching[r2]);
    }
    return total;
  }

  void visit(int row, int matched, double cost) {
    if (cost >= best_cost_) return;
    if (matched == count_) {
      best_cost_ = cost;
      best_ = current_;
      return;
    }
    if (row == cost_.rows() || cost_.rows() - row < count_ - matched) return;
    for (int col = 0; col < cost_.cols(); ++col) {
      if (used_[col] || !allowed_[row][col]) continue;
      used_[col] = true;
      current_[row] = col;
      visit(row + 1, matched + 1, cost + cost_(row, col) + pairwise_cost(current_, row, col));
      current_[row] = -1;
      used_[col] = false;
    }
    visit(row + 1, matched, cost);  // this P node stays unmatched
  }

  const Eigen::MatrixXd& cost_;
  const std::vector<std::vector<bool>>& allowed_;
  int count_;
  Pairwise pairwise_;
  std::vector<bool> used_;
  std::vector<int> current_;
  std::vector<int> best_;
  double best_cost_ = std::numeric_limits<double>::infinity();
};

// The matched junction pair nearest to `anchor` on P (by skeletal geodesic; ties: list order),
// other than the anchor itself; nullptr when there is none.
const MatchedPair* nearest_other_junction_pair(const FeatureGraph& P, const FeatureGraph& Q,
                                               const std::vector<MatchedPair>& pairs,
                                               const MatchedPair& anchor) {
  const MatchedPair* best = nullptr;
  double best_length = std::numeric_limits<double>::infinity();
  for (const MatchedPair& m : pairs) {
    if (m.p == anchor.p || !P.is_junction(m.p) || !Q.is_junction(m.q)) continue;
    if (P.path_length(anchor.p, m.p) < best_length) {
      best_length = P.path_length(anchor.p, m.p);
      best = &m;
    }
  }
  return best;
}

// det[s, a, b] of unit vectors: the handedness of two tips a, b about the reference direction s
// (in [-1, 1]; 0 when any is zero or they are coplanar).
double handedness(const Eigen::Vector3d& s, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  if (s.norm() == 0.0 || a.norm() == 0.0 || b.norm() == 0.0) return 0.0;
  return s.normalized().dot(a.normalized().cross(b.normalized()));
}

// (a, b) -> handedness of the tips nodes[a], nodes[b] about s, directions from the anchor node.
Eigen::MatrixXd handedness_table(const Eigen::Matrix3Xd& x, const std::vector<int>& nodes,
                                 int anchor, const Eigen::Vector3d& s) {
  const int n = static_cast<int>(nodes.size());
  Eigen::MatrixXd table(n, n);
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) {
      table(a, b) = handedness(s, x.col(nodes[a]) - x.col(anchor), x.col(nodes[b]) - x.col(anchor));
    }
  }
  return table;
}

}  // namespace

void SiblingRefinementOptions::validate() const {
  if (max_group_size < 1) throw std::invalid_argument("refine_siblings: max_group_size must be >= 1");
  if (!(handedness_weight >= 0.0)) {
    throw std::invalid_argument("refine_siblings: handedness_weight must be >= 0");
  }
  if (!(leaving_weight >= 0.0)) {
    throw std::invalid_argument("refine_siblings: leaving_weight must be >= 0");
  }
}

SiblingRefinementResult refine_siblings(const FeatureGraph& P, const FeatureGraph& Q,
                                        const std::vector<MatchedPair>& pairs,
                                        const std::vector<std::int64_t>& votes,
                                        const SiblingRefinementOptions& options) {
  if (votes.size() != static_cast<std::size_t>(P.size()) * Q.size()) {
    throw std::invalid_argument("refine_siblings: the vote table must be |P| x |Q|");
  }
  options.validate();
  SiblingRefinementResult result;
  result.pairs = pairs;
  if (!options.enabled || pairs.size() < 3) return result;
  const Eigen::Matrix3Xd& xp = options.use_embedding ? P.embedded : P.position;
  const Eigen::Matrix3Xd& xq = options.use_embedding ? Q.embedded : Q.position;
  const Eigen::Matrix3d rotation = aligning_rotation(xp, xq, pairs);

  std::vector<int> near_p(P.size(), -1), near_q(Q.size(), -1);
  // Tips are grouped under their nearest junction, or their nearest matched junction.
  const bool matched_only = options.group_by_matched_junctions;
  std::vector<char> matched_p(P.junction_count, 0), matched_q(Q.junction_count, 0);
  for (const MatchedPair& m : pairs) {
    if (P.is_junction(m.p) && Q.is_junction(m.q)) matched_p[m.p] = matched_q[m.q] = 1;
  }
  for (int t = P.junction_count; t < P.size(); ++t) {
    near_p[t] = nearest_junction(P, t, matched_only ? &matched_p : nullptr);
  }
  for (int t = Q.junction_count; t < Q.size(); ++t) {
    near_q[t] = nearest_junction(Q, t, matched_only ? &matched_q : nullptr);
  }
  std::vector<int> slot_of_p(P.size(), -1), slot_of_q(Q.size(), -1);
  for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
    slot_of_p[pairs[k].p] = k;
    slot_of_q[pairs[k].q] = k;
  }
  const auto votes_of = [&](int p, int q) {
    return votes[static_cast<std::size_t>(p) * Q.size() + q];
  };

  for (const MatchedPair& anchor : pairs) {
    if (!P.is_junction(anchor.p) || !Q.is_junction(anchor.q)) continue;
    // The group: terminals hanging off this junction pair that are unmatched or matched
    // within the group (a tip matched across groups is left alone).
    Group group;
    for (int t = P.junction_count; t < P.size(); ++t) {
      if (near_p[t] != anchor.p) continue;
      const int slot = slot_of_p[t];
      if (slot < 0) {
        group.p_nodes.push_back(t);
      } else if (near_q[pairs[slot].q] == anchor.q && !Q.is_junction(pairs[slot].q)) {
        group.p_nodes.push_back(t);
        group.slots.push_back(slot);
      }
    }
    for (int t = Q.junction_count; t < Q.size(); ++t) {
      if (near_q[t] != anchor.q) continue;
      const int slot = slot_of_q[t];
      if (slot < 0 || (near_p[pairs[slot].p] == anchor.p && !P.is_junction(pairs[slot].p))) {
        group.q_nodes.push_back(t);
      }
    }
    const int count = static_cast<int>(group.slots.size());
    if (count == 0 || static_cast<int>(group.p_nodes.size()) > options.max_group_size ||
        static_cast<int>(group.q_nodes.size()) > options.max_group_size ||
        (group.p_nodes.size() < 2 && group.q_nodes.size() < 2)) {
      continue;
    }
    ++result.groups;
    // Unit directions from the junction; cost = ||R d_p - d_q||^2.
    const int rows = static_cast<int>(group.p_nodes.size());
    const int cols = static_cast<int>(group.q_nodes.size());
    Eigen::MatrixXd cost(rows, cols);
    std::vector<std::vector<bool>> allowed(rows, std::vector<bool>(cols, false));
    for (int r = 0; r < rows; ++r) {
      const Eigen::Vector3d dp = xp.col(group.p_nodes[r]) - xp.col(anchor.p);
      for (int c = 0; c < cols; ++c) {
        const Eigen::Vector3d dq = xq.col(group.q_nodes[c]) - xq.col(anchor.q);
        const bool usable = dp.norm() > 0.0 && dq.norm() > 0.0;
        cost(r, c) = usable ? (rotation * dp.normalized() - dq.normalized()).squaredNorm() : 4.0;
        allowed[r][c] = votes_of(group.p_nodes[r], group.q_nodes[c]) > 0;
      }
    }
    // Leaving directions, compared after the rotation that aligns the pairs outside the group.
    if (options.leaving_weight > 0.0 && !options.use_embedding && P.leaving.cols() == P.size() &&
        Q.leaving.cols() == Q.size()) {
      std::vector<MatchedPair> outside;
      for (int k = 0; k < static_cast<int>(pairs.size()); ++k) {
        if (std::find(group.slots.begin(), group.slots.end(), k) == group.slots.end()) {
          outside.push_back(pairs[k]);
        }
      }
      const Eigen::Matrix3d aligning = outside.size() >= 3 ? aligning_rotation(xp, xq, outside) : rotation;
      for (int r = 0; r < rows; ++r) {
        const Eigen::Vector3d bp = P.leaving.col(group.p_nodes[r]);
        for (int c = 0; c < cols; ++c) {
          const Eigen::Vector3d bq = Q.leaving.col(group.q_nodes[c]);
          const bool usable = bp.norm() > 0.0 && bq.norm() > 0.0;
          cost(r, c) += options.leaving_weight * (usable ? (aligning * bp - bq).squaredNorm() : 2.0);
        }
      }
    }
    // Relative branch lengths: each tip's skeletal path length from the junction over the
    // group's longest (the nose is the longest tip of the head in nearly every model).
    if (options.length_weight > 0.0) {
      double longest_p = 0.0, longest_q = 0.0;
      for (const int t : group.p_nodes) longest_p = std::max(longest_p, P.path_length(t, anchor.p));
      for (const int t : group.q_nodes) longest_q = std::max(longest_q, Q.path_length(t, anchor.q));
      if (longest_p > 0.0 && longest_q > 0.0) {
        for (int r = 0; r < rows; ++r) {
          const double lp = P.path_length(group.p_nodes[r], anchor.p) / longest_p;
          for (int c = 0; c < cols; ++c) {
            const double d = lp - Q.path_length(group.q_nodes[c], anchor.q) / longest_q;
            cost(r, c) += options.length_weight * d * d;
          }
        }
      }
    }
    if (options.vote_weight > 0.0) {
      std::int64_t most = 1;
      for (const int p : group.p_nodes)
        for (const int q : group.q_nodes) most = std::max(most, votes_of(p, q));
      for (int r = 0; r < rows; ++r)
        for (int c = 0; c < cols; ++c)
          cost(r, c) -= options.vote_weight *
                        static_cast<double>(votes_of(group.p_nodes[r], group.q_nodes[c])) /
                        static_cast<double>(most);
    }
    // Every candidate matching has exactly `count` pairs, so shifting all entries by the same
    // amount keeps the optimum; non-negative entries make the search's pruning valid (the vote
    // term makes entries negative).
    cost.array() -= cost.minCoeff();
    std::vector<int> current(rows, -1);
    for (const int slot : group.slots) {
      const int r =
          static_cast<int>(std::find(group.p_nodes.begin(), group.p_nodes.end(), pairs[slot].p) -
                           group.p_nodes.begin());
      const int c =
          static_cast<int>(std::find(group.q_nodes.begin(), group.q_nodes.end(), pairs[slot].q) -
                           group.q_nodes.begin());
      current[r] = c;
    }
    // Handedness (§4.2's reason for rejecting reflections, applied to one junction's tips): for
    // two matched tips, the sign of det[s, d_a, d_b] about the direction s to the nearest other
    // matched junction must agree on both sides; a disagreement costs up to handedness_weight.
    GroupSearch::Pairwise pairwise;
    Eigen::MatrixXd turn_p, turn_q;
    const MatchedPair* reference = options.handedness_weight > 0.0
                                       ? nearest_other_junction_pair(P, Q, pairs, anchor)
                                       : nullptr;
    if (reference != nullptr) {
      turn_p =
          handedness_table(xp, group.p_nodes, anchor.p, xp.col(reference->p) - xp.col(anchor.p));
      turn_q =
          handedness_table(xq, group.q_nodes, anchor.q, xq.col(reference->q) - xq.col(anchor.q));
      const double weight = options.handedness_weight;
      pairwise = [&turn_p, &turn_q, weight](int r, int c, int r2, int c2) {
        return weight * std::max(0.0, -turn_p(r, r2) * turn_q(c, c2));
      };
    }
    GroupSearch search(cost, allowed, count, pairwise);
    const double current_cost = search.cost_of(current);
    const double best_cost = search.run();
    if (!(best_cost < current_cost - options.min_improvement) || search.best() == current) continue;
    // Write the new pairs into the group's slots, in slot order and P order.
    std::vector<int> slots = group.slots;
    std::sort(slots.begin(), slots.end());
    std::size_t next = 0;
    int changed = 0;
    for (int r = 0; r < rows; ++r) {
      const int c = search.best()[r];
      if (c < 0) continue;
      const int p = group.p_nodes[r], q = group.q_nodes[c];
      if (current[r] == c) {
        result.pairs[slots[next++]] = pairs[slot_of_p[p]];  // unchanged: kept as given
      } else {
        ++changed;
        result.pairs[slots[next++]] = {p, q, votes_of(p, q)};
      }
    }
    ++result.groups_changed;
    result.pairs_changed += changed;
  }
  return result;
}

}  // namespace evbatch
