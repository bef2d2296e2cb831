#!/bin/bash
# Runs a benchmark command at the highest priority this shell may give it: a session and
# autogroup of its own at nice -20, so that builds in other terminals do not take its core (the
# README's timings ran so). Without root nice only warns and runs the command as it is.
#   bench/priority.sh [taskset -c 1] BIN ARGS...
set -u
[ $# -ge 1 ] || { echo "usage: bench/priority.sh COMMAND [ARGS...]" >&2; exit 2; }
exec setsid bash -c 'echo -20 > /proc/self/autogroup 2>/dev/null; exec nice -n -20 "$@"' _ "$@"
