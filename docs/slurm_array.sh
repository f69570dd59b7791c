#!/usr/bin/env bash
# A Monte Carlo campaign as a Slurm job array, without MPI (issue 16 §2). Task i of n runs
# the i-th deterministic slice of every batch of the scenario (`fasp mc --shard i/n`) into
# OUT.shard-i; a job that depends on the whole array (afterok) merges the n folders into
# exactly the files one `fasp mc` would have written in OUT. `fasp merge` refuses (exit 2)
# a missing, duplicated or foreign shard, so a half-finished campaign never yields a table.
#
#   docs/slurm_array.sh SCENARIO RUNS OUT [SHARDS]      # on the login node: submits both jobs
#   e.g. docs/slurm_array.sh assets/scenarios/table2_acc_factors.toml 100000 out/table2 100
#
# Environment: FASP (the fasp executable, default `fasp` on PATH), SEED (default 1),
# CPUS (CPUs per task = fasp --jobs, default 8), TIME (per task, default 04:00:00).
# A task that failed (node lost, time limit) can be resubmitted alone with
#   sbatch --array=<i> --export=ALL,FASP_SHARD_TASK=1 ... (the same command line as below);
# --resume continues its checkpoint, and the merge is then run by hand:
#   fasp merge OUT.shard-* --out OUT
set -euo pipefail
fasp=${FASP:-fasp}
seed=${SEED:-1}

if [ "${FASP_SHARD_TASK:-}" = 1 ]; then
  # Inside the array: one shard, on the CPUs Slurm gave this task.
  scenario=$1 runs=$2 out=$3 n=$4
  i=${SLURM_ARRAY_TASK_ID:?not inside a Slurm job array}
  exec "$fasp" mc --scenario "$scenario" --runs "$runs" --seed "$seed" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
    --shard "$i/$n" --out "$out.shard-$i" --resume
fi

scenario=${1:?usage: $0 SCENARIO RUNS OUT [SHARDS]}
runs=${2:?runs per batch}
out=${3:?output folder}
n=${4:-100}
if [ "$n" -gt "$runs" ]; then
  echo "$0: $n shards for $runs runs: use at most one shard per run" >&2
  exit 2
fi
mkdir -p "$(dirname "$out")"
array=$(sbatch --parsable --job-name=fasp-mc --array="0-$((n - 1))" --cpus-per-task="${CPUS:-8}" \
  --time="${TIME:-04:00:00}" --output="$out.shard-%a.log" --export=ALL,FASP_SHARD_TASK=1 \
  "$0" "$scenario" "$runs" "$out" "$n")
shards=$(for k in $(seq 0 $((n - 1))); do printf '%s ' "$out.shard-$k"; done)
merge=$(sbatch --parsable --job-name=fasp-merge --dependency="afterok:$array" --cpus-per-task=1 \
  --time=00:30:00 --output="$out.merge.log" --wrap "$fasp merge $shards --out $out")
echo "submitted array $array ($n shards of $runs runs per batch) and merge $merge -> $out"
