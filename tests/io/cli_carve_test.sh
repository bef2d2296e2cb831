#!/bin/bash
# `tetdrill mesh --carve` (issue 11): the carved bone as a session that `tetdrill render` opens;
# bad input gives one line, exit 2 and no output. Usage: cli_carve_test.sh TETDRILL DATA_DIR OUT_DIR
set -u
TETDRILL=$1
DATA=$2
OUT=$3
rm -rf "$OUT" && mkdir -p "$OUT/w"
fail=0
HEADSQ=$DATA/ct/headsq-quarter/headsq_itk.mhd
expect() {  # expect CODE DESCRIPTION -- command...
  local code=$1 what=$2
  shift 3
  "$@" >"$OUT/stdout" 2>"$OUT/stderr"
  local rc=$?
  if [ "$rc" != "$code" ]; then
    echo "FAIL: $what: exit $rc, expected $code"; cat "$OUT/stderr"; fail=1
  fi
  if [ "$code" = 2 ]; then
    [ "$(grep -c "error:" "$OUT/stderr")" = 1 ] || { echo "FAIL: $what: not one error line"; cat "$OUT/stderr"; fail=1; }
    [ -z "$(ls -A "$OUT/w")" ] || { echo "FAIL: $what: files left: $(ls -A "$OUT/w")"; fail=1; }
  fi
}
expect 2 "threshold selecting nothing" -- "$TETDRILL" mesh "$HEADSQ" --hu-offset -1024 --carve \
  --threshold 2990:3000 -o "$OUT/w/b.tdsession"
expect 2 "carve into a .vtu" -- "$TETDRILL" mesh "$HEADSQ" --carve -o "$OUT/w/b.vtu"
expect 2 "unknown detail" -- "$TETDRILL" mesh "$HEADSQ" --carve --detail huge -o "$OUT/w/b.tdsession"
expect 2 "carve with --surface" -- "$TETDRILL" mesh "$HEADSQ" --carve -o "$OUT/w/b.tdsession" \
  --surface "$OUT/w/b.vtp"
expect 0 "carve headsq" -- "$TETDRILL" mesh "$HEADSQ" --hu-offset -1024 --carve --detail coarse \
  -o "$OUT/hq.tdsession" --stats "$OUT/hq.json"
grep -q '"live_leaves"' "$OUT/hq.json" || { echo "FAIL: stats without the carve numbers"; fail=1; }
expect 0 "render the carved session" -- "$TETDRILL" render "$OUT/hq.tdsession" --out "$OUT/hq.png"
[ -s "$OUT/hq.png" ] || { echo "FAIL: no picture"; fail=1; }
exit $fail
