# A Monte Carlo campaign fanned out over a CI matrix without MPI (issue 16 §2), GitHub
# Actions syntax (GitLab: `parallel: matrix:` with the same two jobs). Each matrix job runs
# one deterministic slice of every batch (`fasp mc --shard i/n`) and uploads its folder; the
# merge job downloads all of them and writes exactly the files one `fasp mc` would have
# written (runs.csv, summary.json, timing.json per row; table.csv, table.json,
# table_timing.json, scenario.toml). The merge refuses (exit 2) a missing, duplicated or
# foreign shard, so a half-finished or mixed-up campaign cannot produce a table. Every job
# must use the same scenario file, --runs, --seed and shard count.
name: fasp-campaign
on: workflow_dispatch
env:
  SCENARIO: assets/scenarios/table2_acc_factors.toml
  RUNS: "10000"
  SEED: "1"
  SHARDS: "8"
jobs:
  shard:
    runs-on: ubuntu-latest
    container: debian:12
    strategy:
      fail-fast: true
      matrix:
        shard: [0, 1, 2, 3, 4, 5, 6, 7]   # 0 .. SHARDS-1
    steps:
      - run: apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates make
      - uses: actions/checkout@v4
      - run: make build-app                # scripts/install-deps.sh run, then the fasp executable only
      - run: >
          build/app/fasp mc --scenario "$SCENARIO" --runs "$RUNS" --seed "$SEED"
          --shard ${{ matrix.shard }}/$SHARDS --out shard-${{ matrix.shard }}
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.shard }}
          path: shard-${{ matrix.shard }}
  merge:
    needs: shard
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - run: apt-get update -qq && apt-get install -y -qq --no-install-recommends git ca-certificates make
      - uses: actions/checkout@v4
      - run: make build-app
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*                 # each into its own folder shard-<i>/
      - run: build/app/fasp merge shard-* --out table2
      - uses: actions/upload-artifact@v4
        with:
          name: table2
          path: table2
