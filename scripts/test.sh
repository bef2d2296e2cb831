#!/usr/bin/env bash
# Command 2 of the README: install dependencies, build everything (preset `ci`), run the whole
# test suite headless (GUI and rendering tests under xvfb-run), ending with ctest's summary.
# Idempotent: reruns reuse the build folder build/ci.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install-deps.sh
jobs="$(nproc)"
cmake --preset ci
cmake --build --preset ci -j "$jobs"
# One X server for the whole run: the rendering tests need a display (no OSMesa/EGL in Debian's VTK).
xvfb-run -a -s "-screen 0 1280x1024x24" ctest --preset ci -j "$jobs"
