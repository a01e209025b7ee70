#!/bin/bash
# One Slurm array task per shard: task K of --array=1-N runs `evbatch --shard K/N`.
# Submit with scripts/slurm/submit.sh (it also queues the merge), or by hand:
#   sbatch --array=1-N scripts/slurm/evbatch-array.sbatch CONFIG N [evbatch options...]
# Environment: EVBATCH = the evbatch binary (default: evbatch on PATH).
# Resources (docs/cluster.md): a shard runs its pairs on --cpus-per-task threads; memory is
# about 0.5 GB per thread plus one CGAL extraction child per thread (a few hundred MB for 100k
# vertex meshes). Override any #SBATCH line on the sbatch command line.
#SBATCH --job-name=evbatch-shard
#SBATCH --cpus-per-task=4
#SBATCH --mem=8G
#SBATCH --time=04:00:00
set -euo pipefail
if [[ $# -lt 2 ]]; then
  echo "usage: sbatch --array=1-N $0 CONFIG N [evbatch options...]" >&2
  exit 2
fi
config=$1 shards=$2
shift 2
task=${SLURM_ARRAY_TASK_ID:?"not a Slurm array task (submit with --array=1-N)"}
evbatch=${EVBATCH:-evbatch}
echo "evbatch shard $task/$shards on $(hostname) with ${SLURM_CPUS_PER_TASK:-1} threads: $config" >&2
exec "$evbatch" --config "$config" --shard "$task/$shards" --threads "${SLURM_CPUS_PER_TASK:-1}" "$@"
