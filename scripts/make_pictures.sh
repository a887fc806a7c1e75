#!/usr/bin/env bash
# Draws the pictures of the README and docs/benchmarks.md with the module's plot command (after setup.sh).
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/images
mkdir -p "$out"
plot="/usr/bin/python3 -m grasplmi.plot"
export PYTHONPATH="$PWD/build/python${PYTHONPATH:+:$PYTHONPATH}"
$plot iterations examples/paper_ball.json -o "$out/iterations_maxdet_all.png" \
  --title "paper example, maxdet2 (d = 0.01): forces along the iterations (Figs. 4-5)"
$plot iterations examples/paper_ball.json --objective maxdet_cones --weights 0.6 -o "$out/iterations_maxdet_cones.png" \
  --title "paper example, maxdet1 (d = 0.6): forces along the iterations (Figs. 1-3)"
$plot trajectory examples/paper_ball.json -o "$out/trajectory.png"
$plot grasp examples/paper_ball.json -o "$out/grasp_paper.png"
$plot grasp examples/allegro_sphere_0.2kg.json --analysis feasibility -o "$out/grasp_allegro_0.2kg.png"
$plot grasp examples/allegro_sphere_2kg.json --analysis feasibility -o "$out/grasp_allegro_2kg.png"
/usr/bin/python3 examples/refine_grasp.py --picture "$out/refine_grasp.png" > /dev/null
