#!/bin/bash
# CLI-level checks of `tetdrill info` and `tetdrill mesh`: exit codes, one-line errors, and no
# output left behind on bad input. Usage: cli_test.sh TETDRILL DATA_DIR OUT_DIR
set -u
TETDRILL=$1
DATA=$2
OUT=$3
rm -rf "$OUT" && mkdir -p "$OUT"
fail=0
expect() {  # expect CODE DESCRIPTION -- command...
  local code=$1 what=$2
  shift 3
  "$@" >"$OUT/stdout" 2>"$OUT/stderr"
  local rc=$?
  if [ "$rc" != "$code" ]; then
    echo "FAIL: $what: exit $rc, expected $code"; cat "$OUT/stderr"; fail=1
  fi
}
nothing_written() {
  local left
  left=$(ls -A "$OUT/w" 2>/dev/null)
  if [ -n "$left" ]; then echo "FAIL: $1: files left behind: $left"; fail=1; fi
}
mkdir -p "$OUT/w" "$OUT/empty"
HEADSQ=$DATA/ct/headsq-quarter

expect 0 "info headsq" -- "$TETDRILL" info "$HEADSQ/quarter_itk.nhdr" --hu-offset -1024
grep -q "64 x 64 x 93" "$OUT/stdout" || { echo "FAIL: info size"; fail=1; }
expect 2 "info upstream quarter.nhdr" -- "$TETDRILL" info "$HEADSQ/quarter.nhdr"
[ "$(wc -l <"$OUT/stderr")" = 1 ] || { echo "FAIL: error is not one line"; cat "$OUT/stderr"; fail=1; }

for bad in "$HEADSQ/quarter.nhdr" "$OUT/empty" "$OUT/missing.nii"; do
  expect 2 "mesh $bad" -- "$TETDRILL" mesh "$bad" -o "$OUT/w/m.vtu" --surface "$OUT/w/s.vtp" \
    --labels "$OUT/w/l.nrrd" --stats "$OUT/w/s.json"
  nothing_written "mesh $bad"
done
expect 2 "threshold selecting nothing" -- "$TETDRILL" mesh "$HEADSQ/quarter_itk.nhdr" \
  --threshold 5000:6000 -o "$OUT/w/m.vtu" --stats "$OUT/w/s.json"
nothing_written "threshold"
# The library names its parameter ("threshold ..."); the CLI says it as its own flag (issue 15).
grep -q "^tetdrill: error: --threshold 5000:6000 HU selects no voxel" "$OUT/stderr" || { echo "FAIL: threshold error not in CLI wording"; cat "$OUT/stderr"; fail=1; }
expect 2 "bad threshold text" -- "$TETDRILL" mesh "$HEADSQ/quarter_itk.nhdr" --threshold 3x -o "$OUT/w/m.vtu"
expect 2 "bad output extension" -- "$TETDRILL" mesh "$HEADSQ/quarter_itk.nhdr" -o "$OUT/w/m.obj"
expect 2 "missing output folder" -- "$TETDRILL" mesh "$HEADSQ/quarter_itk.nhdr" -o "$OUT/none/m.vtu"
# A self-intersecting surface: TetGen rejects it.
printf 'OFF\n8 8 0\n0 0 0\n4 0 0\n0 4 0\n0 0 4\n1 1 1\n5 1 1\n1 5 1\n1 1 5\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n3 4 6 5\n3 4 5 7\n3 4 7 6\n3 5 6 7\n' >"$OUT/x.off"
expect 2 "self-intersecting surface" -- "$TETDRILL" mesh "$OUT/x.off" -o "$OUT/w/m.vtu" --stats "$OUT/w/s.json"
nothing_written "self-intersecting surface"

expect 0 "mesh femur.off" -- "$TETDRILL" mesh "$DATA/meshes/tetgentests/cgal/femur.off" -o "$OUT/femur.vtu" --surface "$OUT/femur.stl"
[ -s "$OUT/femur.vtu" ] && [ -s "$OUT/femur.stl" ] || { echo "FAIL: femur outputs"; fail=1; }
expect 0 "mesh headsq" -- "$TETDRILL" mesh "$HEADSQ/quarter_itk.nhdr" --hu-offset -1024 \
  --target-triangles 8000 -o "$OUT/h.vtu" --surface "$OUT/h.vtp" --labels "$OUT/h.nrrd" --stats "$OUT/h.json"
for f in h.vtu h.vtp h.nrrd h.json; do [ -s "$OUT/$f" ] || { echo "FAIL: $f missing"; fail=1; }; done
for key in voxels bone_voxels surface_triangles tets min_dihedral_deg volume_mm3 seconds; do
  grep -q "\"$key\"" "$OUT/h.json" || { echo "FAIL: stats lacks $key"; fail=1; }
done
ls -A "$OUT" | grep -q '^\.tetdrill' && { echo "FAIL: temporary files left"; fail=1; }
[ $fail = 0 ] && echo "cli_test: all passed"
exit $fail
