#pragma once
// Electors selection (paper §4): a combinatorial search over sets of feature pairs with the
// cascade of pruning tests T1-T4; every set at level >= 4 that passes is an elector, and each
// elector casts one vote per pair (§5, eq. 3).
//
// The paper expands the tree breadth-first and ran out of memory at deep levels (Table 1, "n/a").
// search_electors enumerates the same tree depth-first and votes on the fly, so memory is
// O(depth * |P||Q| / 64 + |P||Q|) however many electors there are. T1 and T2 are precomputed
// into bit sets over pairs; a child's candidates are its parent's ANDed with one row.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "evbatch/core/feature_graph.h"
#include "evbatch/core/pruning_tests.h"

namespace evbatch {

struct ElectorsSearchOptions {
  double epsilon_c = 0.5;    // eps_C: relative difference bound of T1 and T2 (§4.2)
  double epsilon_rd = 1.0;   // eps_RD: rotation distortion bound of T4 (§4.2)
  // Bound for T2's path-radius test (eq. 2); negative: the paper's shared eps_C.
  double epsilon_path_radius = -1.0;
  int t4_pair_count = 3;     // d: earlier pairs that define A_pq in T4 (§4.2)
  int t2_from_level = 2;     // first level T2 acts at (the paper's Table 1: level 2)
  int t4_from_level = 4;     // first level T4 acts at (Table 1: level 4; needs d + 1 pairs)
  int elector_min_level = 4; // sets at this level and deeper are electors (§4.2)
  bool enable_t1 = true;     // ablation switches
  bool enable_t2 = true;
  bool enable_t3 = true;
  bool enable_t4 = true;
  // Allow junction-terminal pairs after level 1. The paper does not say; level 1 is always
  // junction-junction (§4.1). Scoring only ever labels same-kind pairs correct.
  bool allow_mixed_pairs = false;
  double t4_degenerate_tolerance = 1e-6;  // relative singular value below which T4 rejects
  // Fit T4's map A_pq to all earlier pairs of the set (least squares) instead of the last d.
  // Off: the paper's choice. Measured (README ablation): no better on SMAL or the zoo, and a
  // looser test on large sets (one candidate moves a k-pair fit by ~1/k), so self-similar
  // shapes grow far larger trees (synthetic quadruped 22 x 23: 1.79 M nodes against 193 k).
  bool t4_all_pairs = false;
  // T4 candidates per vector: 0 = AVX2's 4 where the CPU has it, else 2 (AVX-512's 8 measured
  // slower on Zen 4, so only on request); 1, 2, 4 or 8 to force one (narrowed to what the CPU
  // runs). Verdicts, votes and counts are identical at every width.
  int t4_lanes = 0;
  // An elector at level L casts L^vote_level_power votes per pair. 0 is the paper's equal
  // weighting (§5); deeper electors hold a larger share of correct pairs (Table 2).
  int vote_level_power = 0;
  // Mirror veto: an elector whose terminal pairs sum to sum chi_p chi_q < -mirror_veto
  // (terminal_chirality of both models; junction pairs add 0) is the mirror image of the answer
  // and casts no vote. T4 rejects a partial mirror (two limbs swapped, the rest not) but not a
  // whole one where the feature nodes lie near a plane, so without the veto the votes of the
  // true answer and its mirror mix limb by limb. Negative: off (the paper); graphs without
  // chirality are never vetoed. Choice: docs/ablation_*.md.
  double mirror_veto = 0.2;
  int max_level = 0;                      // deepest level expanded; 0 = no limit
  // Caps: 0 = none. When one is hit the search stops and the result says so (never silently).
  std::int64_t max_electors = 0;
  std::int64_t max_tree_nodes = 0;
  double time_limit_seconds = 0.0;  // makes results timing-dependent: off by default
  // User constraints (§6, Limitations): pairs that must appear in every elector. They form the
  // first levels of every path and are not tested; the search continues below them.
  std::vector<FeaturePair> required_pairs;
  // Also find the elector with the largest summed score (the paper's "straightforward
  // solution", §5): a second identical pass over the tree.
  bool find_best_elector = false;

  // Throws std::invalid_argument naming the first option out of its range (levels, d, lanes,
  // vote power, epsilons); search_electors checks the same, plus what depends on the graphs.
  void validate() const;
};

// The pruning tests of the cascade (§4.2), in the order a candidate meets them.
enum class PruningTest : int { kT1 = 0, kT2, kT3, kT4 };
inline constexpr int kPruningTestCount = 4;
// "t1".."t4": the suffix of the "rejected_<name>" counts in pair files and tables.
[[nodiscard]] constexpr const char* pruning_test_name(PruningTest test) {
  constexpr const char* kNames[kPruningTestCount] = {"t1", "t2", "t3", "t4"};
  return kNames[static_cast<int>(test)];
}

struct LevelStatistics {
  int level = 0;
  std::int64_t candidates = 0;  // pairs considered (1-1 and order allowed) at this level
  // Candidates rejected by each test, indexed by PruningTest (a candidate counts once, at the
  // first test it fails).
  std::array<std::int64_t, kPruningTestCount> rejected{};
  std::int64_t t4_degenerate = 0;  // of the T4 rejections, those with a rank-deficient configuration
  std::int64_t tree_nodes = 0;     // accepted sets at this level (Table 1)
  // With a correct-pair mask: pairs summed over this level's sets, and how many were correct
  // (Table 2's percentage is correct_pairs / pairs_in_sets).
  std::int64_t pairs_in_sets = 0;
  std::int64_t correct_pairs = 0;

  [[nodiscard]] std::int64_t& rejected_by(PruningTest test) { return rejected[static_cast<int>(test)]; }
  [[nodiscard]] std::int64_t rejected_by(PruningTest test) const {
    return rejected[static_cast<int>(test)];
  }
  // Adds every count of `other` (the level is kept).
  LevelStatistics& operator+=(const LevelStatistics& other);
  friend bool operator==(const LevelStatistics&, const LevelStatistics&) = default;
};

struct ElectorsSearchResult {
  int p_count = 0;
  int q_count = 0;
  std::vector<std::int64_t> votes;  // s_ij at [p * q_count + q] (eq. 3)
  std::int64_t electors = 0;         // sets at the elector levels that voted
  std::int64_t mirror_electors = 0;  // sets at the elector levels the mirror veto silenced
  std::int64_t tree_nodes = 0;      // all accepted sets, every level
  std::vector<LevelStatistics> levels;  // levels[k - 1] is level k
  bool truncated = false;           // a cap was hit: votes cover part of the tree
  std::string truncation_reason;    // which cap, e.g. "max_electors (1000000)"
  std::vector<FeaturePair> best_elector;  // with find_best_elector
  std::int64_t best_elector_score = 0;
  double seconds = 0.0;
};

// correct_pairs (optional): |P| x |Q| mask, 1 where (p, q) is a ground-truth pair, for the
// per-level correctness statistics only; it never influences the search.
// Throws std::invalid_argument on invalid graphs, options or required pairs.
[[nodiscard]] ElectorsSearchResult search_electors(
    const FeatureGraph& P, const FeatureGraph& Q, const ElectorsSearchOptions& options = {},
    const std::vector<std::uint8_t>* correct_pairs = nullptr);

// The paper's breadth-first expansion, written plainly from the test definitions. It keeps
// every set of a level in memory; max_frontier_sets (0 = none) caps that and is reported.
// A reference for search_electors: both give the same per-level counts and votes.
[[nodiscard]] ElectorsSearchResult search_electors_breadth_first(
    const FeatureGraph& P, const FeatureGraph& Q, const ElectorsSearchOptions& options = {},
    const std::vector<std::uint8_t>* correct_pairs = nullptr, std::int64_t max_frontier_sets = 0);

}  // namespace evbatch
