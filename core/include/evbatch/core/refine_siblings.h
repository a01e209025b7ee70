#pragma once
// Sibling refinement of a finished correspondence: the paper's §6 names small features such as
// ears and nose as its typical error, "due to small nearby features having similar skeletal
// information". Their descriptors (centricity, path lengths, radii) barely differ and T4 fits
// the whole set, where a swap of two nearby tips changes the fit little. What does differ is
// the direction in which each tip leaves its junction (a nose points forward, ears up). This
// pass re-assigns, among the terminals that hang off one matched junction pair, which of them
// are matched to which, by the agreement of those directions after the rotation that best
// aligns the whole correspondence. It never changes how many pairs a group has, never uses a
// pair without votes, and leaves pairs outside such groups alone.

#include <cstdint>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/voting.h"

namespace evbatch {

struct SiblingRefinementOptions {
  // Off is the paper. The defaults below were chosen on SMAL_r half A and confirmed on half B
  // and the zoo: the `*refine*` rows of docs/ablation_smal_r.md and docs/ablation_zoo.md.
  bool enabled = true;
  // Which coordinates give the directions and the aligning rotation: false = the original
  // model positions (R from the matched pairs, so no shared orientation is assumed), true = the
  // MDS pose-normalised embedding T4 uses (§4.2), which keeps a left/right sense poorly.
  bool use_embedding = false;
  // A group is re-assigned only when its cost (sum over its pairs of ||R d_p - d_q||^2 for the
  // unit directions d, in [0, 4] per pair, minus the vote term, plus the length term below)
  // drops by more than this.
  double min_improvement = 0.0;
  // Weight of the votes in the group's cost: each pair adds -vote_weight * s_pq / max s in the
  // group, so directions only overturn near-ties when this is large (dimensionless; 0 = the
  // directions alone, which mislead).
  double vote_weight = 2.0;
  // Weight of a branch-length term: each pair adds length_weight * (l_p - l_q)^2, l = the tip's
  // skeletal path length from the junction over the longest in its group (a nose is the
  // longest tip of a head in nearly every SMAL_r model, ears shorter; dimensionless, 0 = off).
  double length_weight = 4.0;
  // Weight of a handedness term: for each two matched tips of a group, the sign of
  // det[s, d_a, d_b] (unit directions from the junction in the coordinates use_embedding picks,
  // s towards the nearest other matched junction) must agree on both sides, else the pair of
  // pairs costs handedness_weight * |t_p t_q| (t = that determinant; dimensionless, 0 = off). A
  // left/right swap of two tips flips the sign however the limbs are posed, as long as they do
  // not cross (a cyclic permutation of three keeps every sign: the direction term settles
  // those). Must be >= 0 (throws).
  double handedness_weight = 4.0;
  // Weight of a leaving-direction term: each pair adds leaving_weight * ||R' b_p - b_q||^2 (in
  // [0, 4]), b = the direction in which the tip's branch leaves its junction
  // (FeatureGraph::leaving) and R' the rotation that best aligns the matched pairs outside the
  // group (all pairs when fewer than three are outside). An arm leaves the shoulders to its own
  // side however it is posed, where its tip's direction from the junction (the term above) swings
  // with the pose; R' does not lean on the group's own, possibly swapped, pairs. Model
  // coordinates only (no term with use_embedding; dimensionless, 0 = off, must be >= 0). 2 was
  // chosen on SMAL_r half A and confirmed on half B, the zoo and the humans (the `leaving`
  // rows of docs/ablation_generality_*.md).
  double leaving_weight = 2.0;
  // Group each tip under its nearest *matched* junction rather than its nearest junction, so a
  // spurious unmatched junction near a foot does not take the foot out of every group (off: it
  // lost on SMAL_r half B and the zoo).
  bool group_by_matched_junctions = false;
  // Largest number of terminals on either side of a group (the search is exhaustive).
  int max_group_size = 6;
  // Throws std::invalid_argument unless max_group_size >= 1, handedness_weight >= 0 (the group
  // search prunes on partial sums, so the pairwise handedness cost must not be negative) and
  // leaving_weight >= 0.
  void validate() const;
};

struct SiblingRefinementResult {
  // The input's pairs; a re-assigned group's pairs are written back into that group's positions
  // in the list, in P order (pairs it did not change keep their entries).
  std::vector<MatchedPair> pairs;
  int groups = 0;  // junction pairs with terminals considered
  int groups_changed = 0;
  int pairs_changed = 0;
};

// votes: the |P| x |Q| score table of the search (s_pq), for the "no pair without votes" rule
// and the reported votes of changed pairs.
[[nodiscard]] SiblingRefinementResult refine_siblings(const FeatureGraph& P, const FeatureGraph& Q,
                                                      const std::vector<MatchedPair>& pairs,
                                                      const std::vector<std::int64_t>& votes,
                                                      const SiblingRefinementOptions& options = {});

}  // namespace evbatch
