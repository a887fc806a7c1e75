#!/usr/bin/env bash
# Instructions per whole library call (force_optimization: formulation,
# setup, solve, checks), per solve alone on a Solver set up once, and per
# whole call through one GraspSolver (its solver updated in place),
# counted by callgrind as the difference between N and 2N calls: stable on
# noisy machines, where times are not. Run from the repository root after
# scripts/setup.sh (needs valgrind).
#
#   bash bench/instructions.sh [BUILD_DIR] [N]
set -euo pipefail
build=${1:-build}
n=${2:-20}
exe="$build/bench_instructions"
[ -x "$exe" ] || { echo "no $exe: build the benchmarks first" >&2; exit 2; }
command -v valgrind > /dev/null || { echo "valgrind is not installed" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

count() {  # instructions of one run of PROBLEM with CALLS calls (MODE: "" or solve)
  valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$exe" "$1" "$2" $3 > /dev/null 2> "$tmp/log"
  awk '/Collected :/ {print $NF}' "$tmp/log"
}

echo "| problem | instructions per whole call | per solve alone | per whole call through one GraspSolver |"
echo "|---|---:|---:|---:|"
for problem in paper_min_normal paper_min_max_force paper_maxdet_all k16_min_normal k1000_min_normal; do
  calls=$n
  [ "$problem" = k1000_min_normal ] && calls=2  # (each call is ~10^8 instructions already)
  row="| $problem |"
  for mode in "" solve reuse; do
    one=$(count "$problem" "$calls" "$mode")
    two=$(count "$problem" $((2 * calls)) "$mode")
    row="$row $(( (two - one) / calls )) |"
  done
  echo "$row"
done
