#!/usr/bin/env bash
# Reads a recording of `sph` with an independent reader (Python mcap + mcap-protobuf-support).
# Called by .ci/run after the Rust tests; needs the release sph in $CARGO_TARGET_DIR or target/ (cargo build --release).
set -euo pipefail
cd "$(dirname "$0")/.."
venv="${SPH_PY_VENV:-target/py-mcap}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
fi
"$venv/bin/pip" install --quiet --disable-pip-version-check mcap mcap-protobuf-support
sph="${CARGO_TARGET_DIR:-target}/release/sph"
[ -x "$sph" ] || cargo build --release -p sph-cli
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
"$sph" run scenes/hydrostatic.toml --quiet --end-time 0.05 --set time.frame_rate=100 \
    --set 'output.fields=["speed","velocity","density","pressure","layer"]' -o "$work/h.mcap"
"$sph" inspect "$work/h.mcap" --json > "$work/h.json"
"$venv/bin/python" tests/python/check_mcap.py "$work/h.mcap" "$work/h.json"
