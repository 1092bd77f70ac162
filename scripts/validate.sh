#!/usr/bin/env bash
# Regenerates the validation studies and their charts into docs/studies/ (long: not part of the
# tests). Usage: scripts/validate.sh [quick|all]
#   quick  laminar flows, 2D dam break, 2D stability map           (~15 min on 2 cores)
#   all    + the Yeh & Petroff method study at three resolutions    (many hours on 2 cores)
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-quick}
out=docs/studies
cargo build --release -p pumpsph-solver --example study
studies="poiseuille_2d couette_2d dambreak_2d stability_2d"
[ "$mode" = all ] && studies="$studies yeh_petroff_methods"
for s in $studies; do
  echo "== $s"
  ./target/release/examples/study "launch_configs/studies/$s.toml" --out "$out"
done
{
  echo "Generated $(date -u +%Y-%m-%dT%H:%MZ) on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)),"
  echo "commit $(git rev-parse --short HEAD)$(git diff --quiet -- . ":(exclude)$out" || echo ' (with local changes)')."
} > "$out/PROVENANCE.md"
