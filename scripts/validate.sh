#!/usr/bin/env bash
# Regenerates the validation studies and their charts into docs/studies/ (long: not part of the
# tests). Usage: scripts/validate.sh [quick|wet|pump|all|STUDY_NAME] [--resume]
#   quick  laminar flows, 2D dam break, 2D stability map           (~15 min on 2 cores)
#   pump   the 2D pump's H-Q points and resolution study           (~75 min on 2 cores)
#   wet    the wet-bed dam breaks against Stoker                    (~45 min on 2 cores)
#   all    quick + wet + pump + the Yeh & Petroff method study      (many hours on 2 cores)
#   NAME   one study, launch_configs/studies/NAME.toml
# Each study's line in docs/studies/PROVENANCE.md says when, where and from which commit it
# was produced.
set -euo pipefail
cd "$(dirname "$0")/.."
mode=${1:-quick}
# --resume continues studies stopped part way from their saved state (<out>/<name>.resume/).
resume=()
[ "${2:-}" = "--resume" ] && resume=(--resume)
out=docs/studies
# The commit (and whether the tree differs from it) that the binary is built from, taken
# now: a long study can end after later commits.
commit="$(git rev-parse --short HEAD)$(git diff --quiet -- . ":(exclude)$out" || echo ' (with local changes)')"
cargo build --release -p pumpsph
named=0
case "$mode" in
  quick) studies="poiseuille_2d couette_2d dambreak_2d stability_2d" ;;
  wet) studies="stoker_2d stoker_2d_dfsph wet_dambreak_2d" ;;
  pump) studies="pump_2d_hq pump_2d_resolution pump_2d_hq_5mm" ;;
  all) studies="poiseuille_2d couette_2d dambreak_2d stability_2d stoker_2d stoker_2d_dfsph wet_dambreak_2d pump_2d_hq pump_2d_resolution pump_2d_hq_5mm yeh_petroff_methods" ;;
  *) if [ -f "launch_configs/studies/$mode.toml" ]; then studies="$mode"; named=1; else echo "usage: $0 [quick|wet|pump|all|STUDY_NAME] [--resume]" >&2; exit 2; fi ;;
esac
prov="$out/PROVENANCE.md"
mkdir -p "$out"
[ -f "$prov" ] || echo "# Provenance of the study outputs" > "$prov"
# A study resumes only with the executable that saved its state (its fingerprint includes the
# executable's hash), so a fresh start pins a copy of the binary and its commit under
# target/study-pinned/, and --resume runs that copy: later commits that touch the solver do
# not strand hours of saved state.
pins=target/study-pinned
for s in $studies; do
  echo "== $s"
  bin=./target/release/pumpsph
  made="$commit"
  if [ ! -d "$out/$s.resume" ] && [ ${#resume[@]} -gt 0 ] && [ "$named" = 1 ]; then
    # One study named with --resume but no saved state (a new checkout: the states are
    # git-ignored) would start afresh and rewrite its committed tables as it goes; say so
    # instead. (The group modes start the studies without state afresh, as before.)
    echo "error: --resume: no saved state $out/$s.resume/ for study $s (it is git-ignored, so a new checkout has none); run without --resume to start it afresh" >&2
    exit 2
  elif [ ! -d "$out/$s.resume" ]; then
    # A fresh start: pin this build.
    mkdir -p "$pins"
    cp "$bin" "$pins/$s"
    echo "$commit" > "$pins/$s.commit"
  elif [ ${#resume[@]} -gt 0 ] && [ -x "$pins/$s" ]; then
    bin="$pins/$s"
    made="$(cat "$pins/$s.commit" 2>/dev/null || echo unknown)"
    echo "resuming with the build that started it: $bin (commit $made)"
  fi
  "$bin" study "launch_configs/studies/$s.toml" --out "$out" "${resume[@]}"
  line="- \`$s\`: generated $(date -u +%Y-%m-%dT%H:%MZ) on $(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs)), commit $made${resume:+ (resumed from saved state)}"
  grep -v "^- \`$s\`:" "$prov" > "$prov.tmp" || true
  echo "$line" >> "$prov.tmp"
  mv "$prov.tmp" "$prov"
done
# Redraw the combined studies (launch_configs/studies/combined/) that take a table just
# rewritten, with this checkout's build (a pinned build may predate `--combine`); the test
# every_combined_study_matches_its_committed_table fails on a combination left stale.
for s in $studies; do
  for c in launch_configs/studies/combined/*.toml; do
    [ -f "$c" ] && grep -q "/$s\.csv\"" "$c" || continue
    n=$(basename "$c" .toml)
    echo "== redrawing $n (takes $s)"
    ./target/release/pumpsph study --combine "$c" --out "$out" > /dev/null
    grep -v "^- \`$n\` " "$prov" > "$prov.tmp" || true
    echo "- \`$n\` (combined, \`study --combine\`: nothing run): drawn $(date -u +%Y-%m-%dT%H:%MZ) from its members' tables ($c), commit $commit" >> "$prov.tmp"
    mv "$prov.tmp" "$prov"
  done
done
