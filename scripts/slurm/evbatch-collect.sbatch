#!/bin/bash
# One Slurm array task per shard, after every shard succeeded: task K of --array=1-N runs
# `evbatch collect --shard K/N`, the collection stage for shard K's pairs (docs/cluster.md).
# Queued by scripts/slurm/submit.sh with --dependency=afterok:<shard array job>, or by hand:
#   sbatch --array=1-N --dependency=afterok:ARRAY_JOB scripts/slurm/evbatch-collect.sbatch CONFIG N [--out DIR]
# Environment: EVBATCH = the evbatch binary (default: evbatch on PATH).
# One thread; holds the third models' answers (models x k of them, about 0.2 kB each) and one
# batch of its pairs.
#SBATCH --job-name=evbatch-collect
#SBATCH --cpus-per-task=1
#SBATCH --mem=2G
#SBATCH --time=01:00:00
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch --array=1-N $0 CONFIG N [--out DIR]" >&2
  exit 2
fi
config=$1 shards=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?"not a Slurm array task (submit with --array=1-N)"}
evbatch=${EVBATCH:-evbatch}
echo "evbatch collect $task/$shards on $(hostname): $config" >&2
exec "$evbatch" collect --config "$config" --shard "$task/$shards" "$@"
