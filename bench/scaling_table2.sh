#!/usr/bin/env bash
# docs/scaling.md §2: Table II at RUNS (default 1000) runs per row as 1 process x 1 thread,
# 1 process x 2 threads and 2 MPI ranks x 1 thread; prints wall and CPU seconds (of fasp and
# its ranks, /usr/bin/time) and the load average before and after each, then checks that the
# results files of the parallel runs are byte-identical to the 1 x 1 run.
#   bench/scaling_table2.sh BUILD_DIR [OUT_DIR]
set -u
build=$(cd "${1:?build folder}" && pwd)
out=${2:-out/scaling}
F=$build/app/fasp
S=$(cd "$(dirname "$0")/.." && pwd)/assets/scenarios/table2_acc_factors.toml
RUNS=${RUNS:-1000}
mkdir -p "$out" && cd "$out"
run() {
  local name=$1; shift
  rm -rf "$name"
  local before; before=$(cut -d' ' -f1-3 /proc/loadavg)
  /usr/bin/time -f "%e %U %S" -o "$name.time" "$@" --out "$name" > "$name.out" 2> "$name.err"
  local rc=$?
  local after; after=$(cut -d' ' -f1-3 /proc/loadavg)
  read -r wall user sys < "$name.time"
  echo "$name rc=$rc wall_s=$wall cpu_s=$(echo "$user + $sys" | bc) load_before=[$before] load_after=[$after]"
}
run j1 "$F" mc --scenario "$S" --runs "$RUNS" --seed 1 --jobs 1
run j2 "$F" mc --scenario "$S" --runs "$RUNS" --seed 1 --jobs 2
run n2j1 mpirun --oversubscribe --allow-run-as-root -n 2 "$F" mc --scenario "$S" --runs "$RUNS" --seed 1 --jobs 1
for d in j2 n2j1; do
  same=yes
  for f in $(cd j1 && find . -name runs.csv -o -name summary.json -o -name table.json -o -name table.csv); do
    cmp -s "j1/$f" "$d/$f" || same="no ($f)"
  done
  echo "$d results byte-identical to j1: $same"
done
