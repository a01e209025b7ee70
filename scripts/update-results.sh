#!/usr/bin/env bash
# Reruns the default zoo and (when ../shared is present) the SMAL_r set, and writes their
# tables into docs/results_zoo.md and docs/results_smal_r.md (quoted in the README).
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
