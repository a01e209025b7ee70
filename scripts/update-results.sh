#!/usr/bin/env bash
# Reruns the default zoo and (when ../shared is present) the SMAL_r and human sets, and writes
# their tables into docs/results_<set>.md (quoted in the README). With --robustness, also runs
# scripts/robustness on SMAL_r with 5 redraws of the clean set (about 15 minutes on 2 cores) and
# copies its tables into docs/results_robustness.md.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
evbatch=${EVBATCH:-$root/build/pipeline/evbatch}
write_results() {  # name config out_dir
  local name=$1 config=$2 out=$3 doc=$root/docs/results_$1.md
  "$evbatch" --config "$config" --quiet
  {
    echo "# Results: $name"
    echo
    echo "Produced by \`evbatch --config ${config#$root/}\` (tables from \`${out#$root/}/tables/\`)."
    echo
    echo "## Methods (pooled over all scored pairs)"; echo
    cat "$out/tables/methods.md"; echo
    echo "## Per class pair"; echo
    cat "$out/tables/classes.md"; echo
    echo "## Landmark coverage (landmarks that label a feature node within tau: recall's ceiling)"; echo
    cat "$out/tables/coverage.md"; echo
    echo "## Answering search step (0 = the paper's bounds; then relaxed steps)"; echo
    cat "$out/tables/search_steps.md"; echo
    echo "Empty pairs (nothing returned although both models share >= 4 landmarks): $(python3 -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["empty_pairs"]))' "$out/summary.json")"; echo
    echo "## Precision and recall by confidence (pairs kept when confidence >= the threshold)"; echo
    cat "$out/tables/confidence.md"; echo
    echo "## Electors per level (summed over pairs; Tables 1 and 2 of the paper)"; echo
    cat "$out/tables/levels.md"; echo
    if [[ -f $out/tables/pairs_collection_consistency.md ]]; then
      echo "## Per pair, collection consistency (the final answer; precision/recall)"; echo
      cat "$out/tables/pairs_collection_consistency.md"; echo
    fi
    echo "## Per pair, electors voting on its own (precision/recall)"; echo
    cat "$out/tables/pairs_electors_voting.md"
  } > "$doc"
  echo "wrote $doc"
}
bash "$root/scripts/fetch-zoo-meshes.sh" "$root/data/zoo" >/dev/null
write_results zoo "$root/configs/zoo.json" "$root/out/zoo"
if [[ -d $root/../shared/datasets/smal_r ]]; then
  write_results smal_r "$root/configs/smal_r.json" "$root/out/smal_r"
else
  echo "../shared/datasets/smal_r absent: SMAL_r results not updated" >&2
fi
if [[ -d $root/../shared/datasets/humans ]]; then
  write_results humans "$root/configs/humans.json" "$root/out/humans"
else
  echo "../shared/datasets/humans absent: human results not updated" >&2
fi
if [[ ${1:-} == --robustness ]]; then
  if [[ -d $root/../shared/datasets/smal_r ]]; then
    "$root/scripts/robustness" --config "$root/configs/smal_r.json" --out "$root/out/robustness" \
      --draws 5 --evbatch "$evbatch"
    {
      echo "# Results: robustness (SMAL_r variants)"
      echo
      echo "Produced by \`scripts/robustness --config configs/smal_r.json --out out/robustness --draws 5\`"
      echo "(variants: [robustness.md](robustness.md); goal: every variant within 0.03 precision and"
      echo "recall of the clean set and within 0.2 labelled features per model)."
      echo
      cat "$root/out/robustness/robustness.md"
    } > "$root/docs/results_robustness.md"
    echo "wrote $root/docs/results_robustness.md"
  else
    echo "../shared/datasets/smal_r absent: robustness not run" >&2
  fi
fi
