// Matching benchmarks: the depth-first electors search with voting (the paper's "searching
// process", §6 Timing), voting alone, the full three-method match, and the breadth-first
// reference for the DFS/BFS speed and memory ratio.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>

#include "bench_registry.h"
#include "evbatch/core/electors_search.h"
#include "evbatch/core/match_feature_graphs.h"
#include "evbatch/core/voting.h"
#include "heap_tracker.h"
#include "synthetic_pairs.h"

namespace evbatch::bench {
namespace {

// A case's two feature graphs, built on first use (real ones need MDS) and then kept.
class LazyPair {
 public:
  LazyPair(std::string name, std::function<FeatureGraphPair()> make)
      : name_(std::move(name)), make_(std::move(make)) {}
  explicit LazyPair(FeatureGraphPair ready) : name_(ready.name) {
    std::call_once(once_, [&] { pair_ = std::move(ready); });
  }
  [[nodiscard]] const std::string& name() const { return name_; }
  [[nodiscard]] const FeatureGraphPair& get() const {
    std::call_once(once_, [this] { pair_ = make_(); });
    return pair_;
  }

 private:
  std::string name_;
  std::function<FeatureGraphPair()> make_;
  mutable std::once_flag once_;
  mutable FeatureGraphPair pair_;
};

using PairPtr = std::shared_ptr<const LazyPair>;

PairPtr ready(FeatureGraphPair pair) { return std::make_shared<const LazyPair>(std::move(pair)); }

void set_size_counters(benchmark::State& state, const FeatureGraphPair& pair) {
  state.counters["features_p"] = pair.p.size();
  state.counters["features_q"] = pair.q.size();
  state.counters["junctions_p"] = pair.p.junction_count;
  state.counters["junctions_q"] = pair.q.junction_count;
}

void set_search_counters(benchmark::State& state, const ElectorsSearchResult& search) {
  state.counters["electors"] = static_cast<double>(search.electors);
  state.counters["tree_nodes"] = static_cast<double>(search.tree_nodes);
  int deepest = 0;
  for (const LevelStatistics& level : search.levels) {
    if (level.tree_nodes > 0) deepest = level.level;
  }
  state.counters["deepest_level"] = deepest;
  // Work per test: T4 (a 3x3 polar fit) dominates the search's time, so count its calls.
  std::int64_t candidates = 0, t4_tests = 0;
  for (const LevelStatistics& level : search.levels) {
    candidates += level.candidates;
    if (level.level >= ElectorsSearchOptions{}.t4_from_level) {
      t4_tests += level.rejected_by(PruningTest::kT4) + level.tree_nodes;
    }
  }
  state.counters["candidates"] = static_cast<double>(candidates);
  state.counters["t4_tests"] = static_cast<double>(t4_tests);
  if (search.truncated) state.SetLabel("TRUNCATED: " + search.truncation_reason);
}

// Search + greedy voting, the method's cost per pair once the feature graphs exist.
void search_and_vote(benchmark::State& state, const PairPtr& lazy,
                     const ElectorsSearchOptions& search_options = {}) {
  const FeatureGraphPair* pair = &lazy->get();
  const VotingOptions voting_options;
  ElectorsSearchResult search;
  std::int64_t peak_bytes = 0;
  {  // one untimed call for the memory counter
    const HeapPeakScope scope;
    search = search_electors(pair->p, pair->q, search_options);
    const VotingResult voting = select_by_votes(pair->p, pair->q, search.votes, voting_options);
    benchmark::DoNotOptimize(voting.pairs.data());
    peak_bytes = scope.peak_extra_bytes();
  }
  std::size_t matched = 0;
  for (auto _ : state) {
    const ElectorsSearchResult s = search_electors(pair->p, pair->q, search_options);
    const VotingResult v = select_by_votes(pair->p, pair->q, s.votes, voting_options);
    matched = v.pairs.size();
    benchmark::DoNotOptimize(v.pairs.data());
  }
  set_size_counters(state, *pair);
  set_search_counters(state, search);
  state.counters["pairs_matched"] = static_cast<double>(matched);
  state.counters["peak_heap_bytes"] = static_cast<double>(peak_bytes);
}

// match_feature_graphs with its defaults: electors voting, best elector (a second pass over the
// tree) and the assignment baseline, i.e. what the pipeline's pair stage does per pair.
void match_all_methods(benchmark::State& state, const PairPtr& lazy) {
  const FeatureGraphPair* pair = &lazy->get();
  const MatchingOptions options;
  MatchResult result;
  for (auto _ : state) {
    result = match_feature_graphs(pair->p, pair->q, options);
    benchmark::DoNotOptimize(result.electors_voting.pairs.data());
  }
  set_size_counters(state, *pair);
  set_search_counters(state, result.search);
}

// select_by_votes alone on a finished vote table (the paper: "less than a second with 10000
// electors"). Casting the votes happens inside the search, one increment per pair of each
// elector, and is timed there.
void voting_alone(benchmark::State& state, const PairPtr& lazy,
                  std::shared_ptr<const ElectorsSearchResult> search) {
  const FeatureGraphPair* pair = &lazy->get();
  const VotingOptions options;
  std::size_t matched = 0;
  for (auto _ : state) {
    const VotingResult v = select_by_votes(pair->p, pair->q, search->votes, options);
    matched = v.pairs.size();
    benchmark::DoNotOptimize(v.pairs.data());
  }
  set_size_counters(state, *pair);
  set_search_counters(state, *search);
  state.counters["pairs_matched"] = static_cast<double>(matched);
}

// The depth-first search or the breadth-first reference alone (no voting), with peak heap.
void search_only(benchmark::State& state, const PairPtr& lazy, bool breadth_first) {
  const FeatureGraphPair* pair = &lazy->get();
  const ElectorsSearchOptions options;
  auto run = [&] {
    return breadth_first ? search_electors_breadth_first(pair->p, pair->q, options)
                         : search_electors(pair->p, pair->q, options);
  };
  ElectorsSearchResult search;
  std::int64_t peak_bytes = 0;
  {
    const HeapPeakScope scope;
    search = run();
    peak_bytes = scope.peak_extra_bytes();
  }
  for (auto _ : state) {
    const ElectorsSearchResult s = run();
    benchmark::DoNotOptimize(s.votes.data());
  }
  set_size_counters(state, *pair);
  set_search_counters(state, search);
  state.counters["peak_heap_bytes"] = static_cast<double>(peak_bytes);
}

// Real pairs: the one with the most |P||Q| and the one closest to the paper's dog-elephant
// 11 x 23 (each ordered smaller first).
std::vector<PairPtr> real_pairs(const RealDataSet& set) {
  std::vector<PairPtr> pairs;
  const RealModel* largest[2] = {nullptr, nullptr};
  const RealModel* closest[2] = {nullptr, nullptr};
  long best_product = -1;
  double best_distance = 1e300;
  for (std::size_t a = 0; a < set.models.size(); ++a) {
    for (std::size_t b = a + 1; b < set.models.size(); ++b) {
      const RealModel* x = &set.models[a];
      const RealModel* y = &set.models[b];
      if (x->feature_nodes.size() > y->feature_nodes.size()) std::swap(x, y);
      const long product = static_cast<long>(x->feature_nodes.size()) * y->feature_nodes.size();
      if (product > best_product) {
        best_product = product;
        largest[0] = x;
        largest[1] = y;
      }
      const double dp = x->feature_nodes.size() - 11.0, dq = y->feature_nodes.size() - 23.0;
      const double distance = dp * dp + dq * dq;
      if (distance < best_distance) {
        best_distance = distance;
        closest[0] = x;
        closest[1] = y;
      }
    }
  }
  auto add = [&](const char* role, const RealModel* const* models) {
    if (models[0] == nullptr) return;
    const RealModel* p = models[0];
    const RealModel* q = models[1];
    const std::string name = "real/" + set.name + "/" + role + "/" +
                             std::to_string(p->feature_nodes.size()) + "x" +
                             std::to_string(q->feature_nodes.size()) + "/" + p->id + "__" + q->id;
    // The environment outlives the benchmarks, so the models may be referred to.
    pairs.push_back(std::make_shared<const LazyPair>(name, [name, p, q] {
      return FeatureGraphPair{name, p->features(), q->features()};
    }));
  };
  add("largest", largest);
  if (closest[0] != largest[0] || closest[1] != largest[1]) add("near_11x23", closest);
  return pairs;
}

}  // namespace

void register_matching_benchmarks(const BenchEnvironment& environment) {
  std::vector<PairPtr> cases;
  for (const int n : {8, 12, 16, 20, 24}) cases.push_back(ready(make_tree_pair(n)));
  cases.push_back(ready(make_quadruped_pair(11, 23)));
  cases.push_back(ready(make_quadruped_pair(22, 23)));
  cases.push_back(ready(make_unrelated_tree_pair(11, 23)));
  cases.push_back(ready(make_unrelated_tree_pair(22, 23)));
  for (const RealDataSet& set : environment.real_sets) {
    for (const PairPtr& pair : real_pairs(set)) cases.push_back(pair);
  }

  for (const PairPtr& pair : cases) {
    auto* registered =
        benchmark::RegisterBenchmark(("search_vote/" + pair->name()).c_str(),
                                     [pair](benchmark::State& s) { search_and_vote(s, pair); });
    registered->Unit(benchmark::kMillisecond);
    // ~25 s per search (27 million electors): once, whatever --benchmark_repetitions says.
    if (pair->name() == "tree/24x24") registered->Iterations(1)->Repetitions(1);
  }
  // The non-default T4 fitted to all earlier pairs (t4_all_pairs) on the synthetic paper-size
  // cases: a looser test on large sets, so the quadruped's tree is ~9x the default's.
  ElectorsSearchOptions all_pairs;
  all_pairs.t4_all_pairs = true;
  for (const PairPtr& pair : cases) {
    if (pair->name().rfind("quadruped/", 0) != 0 && pair->name().rfind("tree_unrelated/", 0) != 0) {
      continue;
    }
    benchmark::RegisterBenchmark(
        ("search_vote_t4_all_pairs/" + pair->name()).c_str(),
        [pair, all_pairs](benchmark::State& s) { search_and_vote(s, pair, all_pairs); })
        ->Unit(benchmark::kMillisecond);
  }
  for (const PairPtr& pair : cases) {
    const bool wanted = pair->name() == "quadruped/22x23" || pair->name().rfind("real/", 0) == 0;
    if (!wanted) continue;
    benchmark::RegisterBenchmark(("match_all/" + pair->name()).c_str(), [pair](
                                                                            benchmark::State& s) {
      match_all_methods(s, pair);
    })->Unit(benchmark::kMillisecond);
  }

  // Voting alone on the vote table of the first synthetic case with >= 10,000 electors.
  for (const PairPtr& pair : cases) {
    if (pair->name().rfind("tree/", 0) != 0) continue;  // synthetic, in size order
    const FeatureGraphPair& graphs = pair->get();
    auto search = std::make_shared<const ElectorsSearchResult>(search_electors(graphs.p, graphs.q));
    if (search->electors < 10000) continue;
    benchmark::RegisterBenchmark(
        ("voting/electors_10k_plus/" + pair->name()).c_str(),
        [pair, search](benchmark::State& s) { voting_alone(s, pair, search); })
        ->Unit(benchmark::kMicrosecond);
    break;
  }

  // Depth-first vs breadth-first at sizes the breadth-first reference handles.
  for (const int n : {8, 12}) {
    const PairPtr pair = ready(make_tree_pair(n));
    for (const bool bfs : {false, true}) {
      benchmark::RegisterBenchmark(
          (std::string("dfs_vs_bfs/") + (bfs ? "bfs/" : "dfs/") + pair->name()).c_str(),
          [pair, bfs](benchmark::State& s) { search_only(s, pair, bfs); })
          ->Unit(benchmark::kMillisecond);
    }
  }
}

}  // namespace evbatch::bench
