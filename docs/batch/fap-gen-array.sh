#!/usr/bin/env bash
# One task of a Slurm job array: generates its share of a corpus with fap-gen.
#
#   sbatch --array=0-99 docs/batch/fap-gen-array.sh
#
# LIST (default list.txt) holds one input path per line; task k of n takes lines k, k+n,
# k+2n, ... so every input belongs to exactly one task, whatever the array's size.
# OUT_DIR (default faps) receives <input's stem>.fap for each. Extra fap-gen flags can be
# given in FAP_GEN_FLAGS (for example "--fps 30 --seed 7"). The task's exit status is
# fap-gen's: 0, 1 if an input was invalid, 2 if one could not be read or written.
#SBATCH --job-name=fap-gen
#SBATCH --cpus-per-task=1
#SBATCH --output=fap-gen-%A_%a.log
set -euo pipefail

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ] || [ -z "${SLURM_ARRAY_TASK_COUNT:-}" ]; then
  echo "fap-gen-array.sh: run this as a Slurm array job (sbatch --array=0-N); SLURM_ARRAY_TASK_ID is not set" >&2
  exit 2
fi
list=${LIST:-list.txt}
out=${OUT_DIR:-faps}
tasks=$SLURM_ARRAY_TASK_COUNT
task=$((SLURM_ARRAY_TASK_ID - ${SLURM_ARRAY_TASK_MIN:-0}))

mapfile -t inputs < <(awk -v n="$tasks" -v k="$task" 'NF && (NR - 1) % n == k' "$list")
if [ "${#inputs[@]}" -eq 0 ]; then
  echo "task $task of $tasks: no inputs"
  exit 0
fi
# shellcheck disable=SC2086 # FAP_GEN_FLAGS is a list of flags
exec fap-gen ${FAP_GEN_FLAGS:-} -q --out-dir "$out" "${inputs[@]}"
