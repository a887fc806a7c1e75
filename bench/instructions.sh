#!/usr/bin/env bash
# Instructions per whole library call (force_optimization: formulation,
# setup or update of its thread's solver, solve, checks), per whole call
# that is the first of its shape (cold: formulation, setup and solve from
# nothing), and per solve alone on a Solver set up once,
# counted by callgrind as the difference between N and 2N calls: stable on
# noisy machines, where times are not. Run from the repository root after
# scripts/setup.sh (needs valgrind).
#
# Then the trajectory of section V.C (a run: the start and 100 warm-started
# steps), whole against its solves (Solver::solve's inclusive count).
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

count() {  # instructions of one run of PROBLEM with CALLS calls (MODE: "", cold or solve)
  valgrind --tool=callgrind --callgrind-out-file="$tmp/out" "$exe" "$1" "$2" $3 > /dev/null 2> "$tmp/log"
  awk '/Collected :/ {print $NF}' "$tmp/log"
}

echo "| problem | instructions per whole call | per cold whole call | per solve alone | whole / solve | cold / solve |"
echo "|---|---:|---:|---:|---:|---:|"
for problem in paper_min_normal paper_min_max_force paper_maxdet_all k16_min_normal k1000_min_normal; do
  calls=$n
  [ "$problem" = k1000_min_normal ] && calls=2  # (each call is ~10^8 instructions already)
  row="| $problem |"
  per=()
  for mode in "" cold solve; do
    one=$(count "$problem" "$calls" "$mode")
    two=$(count "$problem" $((2 * calls)) "$mode")
    per+=($(( (two - one) / calls )))
  done
  ratios=$(awk -v w="${per[0]}" -v c="${per[1]}" -v s="${per[2]}" 'BEGIN { printf "%.2f | %.2f", w / s, c / s }')
  echo "$row ${per[0]} | ${per[1]} | ${per[2]} | $ratios |"
done

solves() {  # instructions inside Solver::solve of the last count's run
  callgrind_annotate --inclusive=yes "$tmp/out" 2> /dev/null |
    awk '/grasplmi::solver::Solver::solve\((Eigen|\))/ {gsub(",", "", $1); total += $1} END {print total + 0}'
}
one=$(count paper_trajectory 2 ""); one_solves=$(solves)
two=$(count paper_trajectory 4 ""); two_solves=$(solves)
awk -v w=$(( (two - one) / 2 )) -v s=$(( (two_solves - one_solves) / 2 )) 'BEGIN {
  printf "\ntrajectory (paper_ball.json, 100 steps): %d instructions a run, its solves %d: %.2fx\n", w, s, w / s }'

echo
echo "| closure | instructions per call | with its gradient | ratio |"
echo "|---|---:|---:|---:|"
for problem in k4_closure k16_closure k64_closure k256_closure; do
  calls=$n
  [ "$problem" = k256_closure ] && calls=2  # (each call is ~10^7 instructions already)
  per=()
  for mode in "" gradient; do
    one=$(count "$problem" "$calls" "$mode")
    two=$(count "$problem" $((2 * calls)) "$mode")
    per+=($(( (two - one) / calls )))
  done
  awk -v p="$problem" -v a="${per[0]}" -v b="${per[1]}" 'BEGIN { printf "| %s | %d | %d | %.2fx |\n", p, a, b, b / a }'
done
