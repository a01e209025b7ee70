#!/bin/bash
# Combines the N shard results into the outputs of one run (tables, summary.json, report/).
# Queued by scripts/slurm/submit.sh with --dependency=afterok:<collection array job>, or by hand:
#   sbatch --dependency=afterok:COLLECT_JOB scripts/slurm/evbatch-merge.sbatch CONFIG N [--out DIR]
# Environment: EVBATCH = the evbatch binary (default: evbatch on PATH).
# One thread; copies the shards' databases (and pair files), runs the collection stage unless
# every shard's `evbatch collect` answers fit, and renders the HTML report (reads every mesh once).
#SBATCH --job-name=evbatch-merge
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G
#SBATCH --time=01:00:00
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch $0 CONFIG N [--out DIR]" >&2
  exit 2
fi
config=$1 shards=$2
shift 2
evbatch=${EVBATCH:-evbatch}
exec "$evbatch" merge --config "$config" --shards "$shards" "$@"
