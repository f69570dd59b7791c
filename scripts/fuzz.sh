#!/usr/bin/env bash
# `make fuzz`: one libFuzzer process on the scenario reader + a short closed loop.
#   scripts/fuzz.sh BUILD_DIR SECONDS
# The corpus lives in BUILD_DIR/corpus (seeded from assets/scenarios/ and the kept
# regression inputs fuzz/regressions/); crashes, timeouts and OOMs go to
# BUILD_DIR/artifacts/. Copy a fixed crasher into fuzz/regressions/ (the suite replays
# every file there: tests/sim/fuzz_regression_test.cpp).
set -euo pipefail
dir=${1:?build dir}
seconds=${2:-60}
root=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$dir/corpus" "$dir/artifacts"
cp -n "$root"/assets/scenarios/*.toml "$dir/corpus/" 2>/dev/null || true
cp -n "$root"/fuzz/regressions/* "$dir/corpus/" 2>/dev/null || true
cd "$dir"
# fork=1 + ignore_*: the campaign goes on after a finding (one fuzzing process).
./fasp_scenario_fuzzer -fork=1 -ignore_crashes=1 -ignore_timeouts=1 -ignore_ooms=1 \
  -max_len=8192 -timeout=10 -rss_limit_mb=2048 -dict="$root/fuzz/scenario.dict" \
  -artifact_prefix=artifacts/ -max_total_time="$seconds" -print_final_stats=1 corpus 2>&1 | tee fuzz.log | \
  grep -E "^#|INFO: fuzzed|crash|Timeout|oom|ERROR" || true
echo "fuzz: corpus $(ls corpus | wc -l) files, findings: $(ls artifacts | wc -l) in $dir/artifacts"
