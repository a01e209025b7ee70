#pragma once
// The matching methods a run reports: electors voting (the paper), its two baselines, and the
// collection stage that re-chooses electors voting's answers from all pairs. Their names are the
// keys of every output file and table; their titles are what pages and tables show.

#include <array>
#include <optional>
#include <string>
#include <string_view>

namespace evbatch::eval {

enum class Method {
  kElectorsVoting,         // §5: votes of the electors, greedy 1-1 with topology checks
  kBestElector,            // §5's straightforward solution: the elector with the largest score
  kAssignment,             // Hungarian assignment on descriptor similarity alone (no electors)
  kCollectionConsistency,  // electors voting's answers re-chosen from all pairs of the collection
};

inline constexpr std::array<Method, 4> kAllMethods = {
    Method::kElectorsVoting, Method::kBestElector, Method::kAssignment,
    Method::kCollectionConsistency};

// "electors_voting", "best_elector", "assignment", "collection_consistency".
[[nodiscard]] constexpr const char* name(Method method) {
  switch (method) {
    case Method::kElectorsVoting: return "electors_voting";
    case Method::kBestElector: return "best_elector";
    case Method::kAssignment: return "assignment";
    case Method::kCollectionConsistency: return "collection_consistency";
  }
  return "";
}

// "electors voting", "best elector", "assignment", "collection consistency".
[[nodiscard]] constexpr const char* title(Method method) {
  switch (method) {
    case Method::kElectorsVoting: return "electors voting";
    case Method::kBestElector: return "best elector";
    case Method::kAssignment: return "assignment";
    case Method::kCollectionConsistency: return "collection consistency";
  }
  return "";
}

// The method `text` names (name()), or nullopt.
[[nodiscard]] std::optional<Method> method_from_name(std::string_view text);

// The title of a method name: title() for a known one, else the name with '_' shown as ' '.
[[nodiscard]] std::string method_title(std::string_view method_name);

// "electors_voting, best_elector, assignment, collection_consistency": for error messages.
[[nodiscard]] std::string method_names();

}  // namespace evbatch::eval
