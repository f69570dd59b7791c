#!/usr/bin/env bash
# A Monte Carlo campaign as a Slurm job array without MPI (issue 16 §2): task i of n runs
# the i-th deterministic slice of every batch (`fasp mc --shard i/n`) into its own folder;
# a dependent job merges the n folders into exactly the files one `fasp mc` would write.
#
#   sbatch --array=0-99 docs/slurm_array.sh assets/scenarios/table2_acc_factors.toml 100000 out/table2
#   (then, once all tasks are done; the script submits this for you when run outside Slurm:)
#   fasp merge out/table2.shard-* --out out/table2
#
# Each task uses the CPUs Slurm gives it (--cpus-per-task) as --jobs threads. The seed and
# run count must be the same for every task: merge refuses shards that differ (exit 2).
#SBATCH --job-name=fasp-mc
#SBATCH --cpus-per-task=8
#SBATCH --time=04:00:00
#SBATCH --output=fasp-mc-%A_%a.log
set -euo pipefail
scenario=${1:?scenario file}
runs=${2:?runs per batch}
out=${3:?output folder}
seed=${SEED:-1}
fasp=${FASP:-fasp}

if [ -z "${SLURM_ARRAY_TASK_ID:-}" ]; then
  echo "submit with: sbatch --array=0-<n-1> $0 $scenario $runs $out" >&2
  exit 2
fi
n=${SLURM_ARRAY_TASK_COUNT:?run as a job array starting at 0}
i=$SLURM_ARRAY_TASK_ID
"$fasp" mc --scenario "$scenario" --runs "$runs" --seed "$seed" --jobs "${SLURM_CPUS_PER_TASK:-1}" \
  --shard "$i/$n" --out "$out.shard-$i" --resume

# The last task to start queues the merge after the whole array (afterok: only if every
# task succeeded; a failed task can be rerun alone, --resume continues its checkpoint).
if [ "$i" -eq "$SLURM_ARRAY_TASK_MAX" ]; then
  sbatch --dependency="afterok:${SLURM_ARRAY_JOB_ID}" --job-name=fasp-merge --wrap \
    "$fasp merge $(for k in $(seq 0 $((n - 1))); do printf '%s ' "$out.shard-$k"; done) --out $out"
fi
