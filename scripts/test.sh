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
# The display tests (label app) get one retry: about one run in three, one or two of them lose their
# X connection under Xvfb ("bad X server connection") and pass when rerun; a real failure fails
# twice. Everything else runs once.
xvfb-run -a -s "-screen 0 1280x1024x24" bash -c '
  set -e
  ctest --preset ci -j "$1" -LE "^app$"
  ctest --preset ci -j "$1" -L "^app$" --repeat until-pass:2
' _ "$jobs"
