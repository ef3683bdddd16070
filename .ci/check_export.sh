#!/usr/bin/env bash
# Reads the files of `sph export` with independent readers (Python meshio for VTK, plyfile
# for PLY) and compares them with the recording. Called by .ci/run after the Rust tests;
# needs the release sph in $CARGO_TARGET_DIR or target/ (cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${SPH_PY_VENV:-target/py-mcap}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check \
    mcap mcap-protobuf-support meshio plyfile numpy
sph="${CARGO_TARGET_DIR:-target}/release/sph"
[ -x "$sph" ] || cargo build --release -p sph-cli
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$sph" run scenes/hydrostatic.toml --quiet --end-time 0.03 --set time.frame_rate=100 \
    --set 'output.fields=["speed","velocity","density","pressure","layer","id"]' -o "$work/h.mcap"
"$sph" export "$work/h.mcap" --format vtk -o "$work/vtk" --every 2
"$sph" export "$work/h.mcap" --format ply -o "$work/ply" --frames 1:
"$venv/bin/python" tests/python/check_export.py "$work/h.mcap" "$work/vtk" "$work/ply"
