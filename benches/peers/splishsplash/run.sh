#!/usr/bin/env bash
# SPlisHSPlasH's WCSPH on our benchmark dam break: installs pysplishsplash from PyPI into a
# virtual environment under target/ (once), then runs dam_break.py on 2 OpenMP threads.
# usage: benches/peers/splishsplash/run.sh ACROSS STEPS WARMUP   (default 43 30 3)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="${SPLISHSPLASH_VENV:-$here/../../../target/peers/splishsplash-venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet pysplishsplash==2.19.0
fi
# The wheel bundles its own libGLdispatch; with the system's libGLX loaded beside it the
# import crashed in __glDispatchInit (2.19.0, Debian 12). The system's copy first avoids it.
if [ -e /lib/x86_64-linux-gnu/libGLdispatch.so.0 ]; then
    export LD_PRELOAD=/lib/x86_64-linux-gnu/libGLdispatch.so.0
fi
export OMP_NUM_THREADS="${OMP_NUM_THREADS:-2}"
"$venv/bin/python" -u "$here/dam_break.py" "${1:-43}" "${2:-30}" "${3:-3}" | grep '^splishsplash'
