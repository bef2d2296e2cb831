#!/usr/bin/env bash
# Command 2 of the README: install dependencies, build everything (preset `ci`), run the whole
# test suite headless, ending with ctest's summary. Idempotent: reruns reuse the build folder build/ci.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install-deps.sh
jobs="$(nproc)"
cmake --preset ci
cmake --build --preset ci -j "$jobs"
status=0
# The rendering tests (label render: image baselines, the render library, `tetdrill render`) need
# no display server: they render through EGL on Mesa's surfaceless platform. They run outside
# xvfb-run with DISPLAY unset, once: no display, so no lost display connection to retry.
env -u DISPLAY ctest --preset ci -j "$jobs" -L "^render$" || status=$?
# One X server for the rest: the GUI (xcb) and the EGL-against-X11 comparison need a display.
# The display tests (label app) get one retry: now and then one of them loses its X connection
# under Xvfb ("bad X server connection") and passes when rerun; a real failure fails twice.
# Everything else runs once.
xvfb-run -a -s "-screen 0 1280x1024x24" bash -c '
  rc=0
  ctest --preset ci -j "$1" -LE "^(app|render)$" || rc=$?
  ctest --preset ci -j "$1" -L "^app$" --repeat until-pass:2 || rc=$?
  exit $rc
' _ "$jobs" || status=$?
exit "$status"
