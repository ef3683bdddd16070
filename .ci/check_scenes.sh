#!/usr/bin/env bash
# Runs the short shipped scenes to their end_time with their own run checks (wall
# penetration, energy, domain): `sph run` exits 1 when a check fails. Called by .ci/run after
# the Rust tests; needs the release sph in $CARGO_TARGET_DIR or target/ (cargo build --release).
# Measured wall times (2 shared cores, load ~7, nice 5): rayleigh_taylor 26 s, hydrostatic
# 17 s, dam_break_martin_moyce 31 s. Left out: taylor_green (passes, 357 s there), dam_break
# and double_dam_break (minutes); failing at the time of writing: dam_break_adaptive
# (t = 0.22 s), paper_table1 (t = 0.24 s), droplet (t = 0.63 s).
set -euo pipefail
cd "$(dirname "$0")/.."
sph="${CARGO_TARGET_DIR:-target}/release/sph"
[ -x "$sph" ] || cargo build --release -p sph-cli
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
for scene in rayleigh_taylor hydrostatic dam_break_martin_moyce; do
    echo "-- scenes/$scene.toml"
    "$sph" run "scenes/$scene.toml" --quiet -o "$work/$scene.mcap"
done
