#!/usr/bin/env bash
# Runs a batch plan as shards through GNU parallel, merges them and checks the result: every
# run of the plan exactly once, all done, integrity ok. The cluster flow of docs/cluster.md on
# one machine. Usage: scripts/shard-smoke.sh [PLAN] [SHARDS]
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
plan=${1:-$here/experiments/plans/landmark-noise.yaml}
shards=${2:-4}
robocoop=$here/build/robocoop
command -v parallel >/dev/null || "$here/scripts/bootstrap.sh" parallel
[[ -x $robocoop ]] || { echo "shard-smoke: build robocoop first (make build)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
expected=$("$robocoop" check "$plan" | sed -n 's/.*, \([0-9]*\) runs of .*/\1/p')
seq 0 $((shards - 1)) | parallel --halt now,fail=1 \
  "$robocoop batch '$plan' --db '$out/shard-{}.sqlite' --shard {}/$shards -j 1 --quiet"
"$robocoop" merge "$out/merged.sqlite" "$out"/shard-*.sqlite
"$robocoop" merge --quiet "$out/merged.sqlite" "$out"/shard-*.sqlite  # idempotent
got=$(sqlite3 "$out/merged.sqlite" "SELECT count(*) FROM runs WHERE status='done'")
distinct=$(sqlite3 "$out/merged.sqlite" "SELECT count(DISTINCT params || '/' || seed) FROM runs")
check=$(sqlite3 "$out/merged.sqlite" "PRAGMA integrity_check")
echo "shard-smoke: $shards shards, $got done of $expected planned, $distinct distinct, integrity $check"
[[ $got == "$expected" && $distinct == "$expected" && $check == ok ]]
