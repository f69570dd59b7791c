# A Monte Carlo campaign fanned out over a CI matrix without MPI (issue 16 §2), GitHub
# Actions syntax (GitLab: `parallel: matrix:` with the same two jobs). Each matrix job runs
# one deterministic slice (`fasp mc --shard i/n`) and uploads its folder; the merge job
# downloads all of them and writes exactly the files one `fasp mc` would have written.
# The merge refuses (exit 2) a missing, duplicated or foreign shard, so a half-finished or
# mixed-up campaign cannot produce a table.
name: fasp-campaign
on: workflow_dispatch
jobs:
  shard:
    runs-on: ubuntu-latest
    container: debian:12
    strategy:
      matrix:
        shard: [0, 1, 2, 3, 4, 5, 6, 7]
    steps:
      - uses: actions/checkout@v4
      - run: make build
      - run: >
          build/app/fasp mc --scenario assets/scenarios/table2_acc_factors.toml
          --runs 10000 --seed 1 --shard ${{ matrix.shard }}/8 --out shard-${{ matrix.shard }}
      - uses: actions/upload-artifact@v4
        with:
          name: shard-${{ matrix.shard }}
          path: shard-${{ matrix.shard }}
  merge:
    needs: shard
    runs-on: ubuntu-latest
    container: debian:12
    steps:
      - uses: actions/checkout@v4
      - run: make build
      - uses: actions/download-artifact@v4
        with:
          pattern: shard-*
      - run: build/app/fasp merge shard-* --out table2
      - uses: actions/upload-artifact@v4
        with:
          name: table2
          path: table2
