#!/usr/bin/env bash
# Command 1 of the README: install dependencies, build (preset `release`) and open the GUI on the
# bundled sample CT (data/samples/headsq-quarter: segmented and meshed on open), ready to drill.
# Extra arguments go to tetdrill-gui (e.g. another file, or cube12).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install-deps.sh
cmake --preset release
cmake --build --preset release -j "$(nproc)"
gui=build/release/app/gui/tetdrill-gui
if [ $# -eq 0 ]; then
  set -- data/samples/headsq-quarter/headsq_itk.mhd --hu-offset -1024
fi
# VTK is embedded in a native X11 window (see doc/01-architecture.md): use the xcb platform
# (XWayland on a Wayland desktop).
export QT_QPA_PLATFORM="${QT_QPA_PLATFORM:-xcb}"
if [ -z "${DISPLAY:-}" ]; then
  echo "run-sample: no DISPLAY; starting under xvfb-run (nothing will be visible)" >&2
  exec xvfb-run -a -s "-screen 0 1280x1024x24" "$gui" "$@"
fi
exec "$gui" "$@"
