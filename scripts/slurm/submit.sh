#!/bin/bash
# Submits a sharded evbatch run to Slurm: an array of N shard tasks, an array of N collection
# tasks (`evbatch collect`) that starts when every shard has succeeded, and a merge job that
# starts when every collection task has succeeded (--dependency=afterok). Prints the job ids.
#
#   scripts/slurm/submit.sh CONFIG N
#
# Environment (all optional):
#   EVBATCH             evbatch binary (default: <repo>/build/pipeline/evbatch, else evbatch on PATH)
#   EVBATCH_OUT         output folder (default: the config's output_dir); shards go to OUT/shards/
#   EVBATCH_CACHE       skeleton cache shared by all shards (default: the config's cache_dir)
#   EVBATCH_LOG_DIR     where the jobs' logs go (default: ./slurm-logs)
#   EVBATCH_SBATCH_ARGS extra sbatch options for both jobs (e.g. "--partition=short")
#   EVBATCH_SHARD_ARGS  extra sbatch options for the array (e.g. "--cpus-per-task=8 --mem=16G")
#   EVBATCH_COLLECT_ARGS extra sbatch options for the collection array
#   EVBATCH_MERGE_ARGS  extra sbatch options for the merge
# Every path must be visible from the compute nodes (a shared file system).
set -euo pipefail
if [[ $# -ne 2 || ! $2 =~ ^[1-9][0-9]*$ ]]; then
  echo "usage: $0 CONFIG N   (N >= 1 shards)" >&2
  exit 2
fi
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
config=$(realpath "$1")
shards=$2
if [[ -z ${EVBATCH:-} ]]; then
  if [[ -x $repo/build/pipeline/evbatch ]]; then EVBATCH=$repo/build/pipeline/evbatch; else EVBATCH=$(command -v evbatch || true); fi
fi
if [[ -z $EVBATCH || ! -x $EVBATCH ]]; then
  echo "error: no evbatch binary (build it, or set EVBATCH)" >&2
  exit 2
fi
EVBATCH=$(realpath "$EVBATCH")
log_dir=$(realpath -m "${EVBATCH_LOG_DIR:-slurm-logs}")
mkdir -p "$log_dir"

shard_opts=() merge_opts=()
if [[ -n ${EVBATCH_OUT:-} ]]; then
  out=$(realpath -m "$EVBATCH_OUT")
  shard_opts+=(--out "$out")
  merge_opts+=(--out "$out")
fi
if [[ -n ${EVBATCH_CACHE:-} ]]; then shard_opts+=(--cache "$(realpath -m "$EVBATCH_CACHE")"); fi
read -r -a common <<<"${EVBATCH_SBATCH_ARGS:-}"
read -r -a shard_sbatch <<<"${EVBATCH_SHARD_ARGS:-}"
read -r -a collect_sbatch <<<"${EVBATCH_COLLECT_ARGS:-}"
read -r -a merge_sbatch <<<"${EVBATCH_MERGE_ARGS:-}"

array_job=$(sbatch --parsable --array="1-$shards" --export="ALL,EVBATCH=$EVBATCH" \
  --output="$log_dir/evbatch-shard-%A_%a.log" "${common[@]}" "${shard_sbatch[@]}" \
  "$here/evbatch-array.sbatch" "$config" "$shards" "${shard_opts[@]}")
array_job=${array_job%%;*}  # --parsable prints "id[;cluster]"
collect_job=$(sbatch --parsable --array="1-$shards" --dependency="afterok:$array_job" \
  --kill-on-invalid-dep=yes --export="ALL,EVBATCH=$EVBATCH" \
  --output="$log_dir/evbatch-collect-%A_%a.log" "${common[@]}" "${collect_sbatch[@]}" \
  "$here/evbatch-collect.sbatch" "$config" "$shards" "${merge_opts[@]}")
collect_job=${collect_job%%;*}
merge_job=$(sbatch --parsable --dependency="afterok:$collect_job" --kill-on-invalid-dep=yes \
  --export="ALL,EVBATCH=$EVBATCH" --output="$log_dir/evbatch-merge-%j.log" "${common[@]}" \
  "${merge_sbatch[@]}" "$here/evbatch-merge.sbatch" "$config" "$shards" "${merge_opts[@]}")
merge_job=${merge_job%%;*}
echo "array job $array_job ($shards shards), collection array job $collect_job, merge job $merge_job; logs in $log_dir"
echo "ARRAY_JOB=$array_job COLLECT_JOB=$collect_job MERGE_JOB=$merge_job"
