#!/bin/bash
# Corrupt CT inputs through `tetdrill info` and `mesh` (issue 14): exit 2 and exactly one line on
# stderr (no raw ITK/VTK/GDCM/MetaIO text), or with --skip-unreadable a warning per skipped file.
# The inputs are built in OUT_DIR from ../shared/data. Usage: cli_corrupt_test.sh TETDRILL DATA OUT
set -u
TETDRILL=$1
DATA=$2
OUT=$3
rm -rf "$OUT" && mkdir -p "$OUT/w"
fail=0
one_line_error() {  # one_line_error DESCRIPTION FRAGMENT -- command...
  local what=$1 fragment=$2
  shift 3
  "$@" >"$OUT/stdout" 2>"$OUT/stderr"
  local rc=$?
  if [ "$rc" != 2 ]; then echo "FAIL: $what: exit $rc, expected 2"; cat "$OUT/stderr"; fail=1; fi
  # One line besides mesh's own progress lines ("tetdrill mesh: ...").
  if [ "$(grep -vc '^tetdrill mesh: ' "$OUT/stderr")" != 1 ]; then
    echo "FAIL: $what: stderr is not one line:"; cat "$OUT/stderr"; fail=1
  fi
  grep -q -- "$fragment" "$OUT/stderr" || { echo "FAIL: $what: no '$fragment' in:"; cat "$OUT/stderr"; fail=1; }
}
HEADSQ=$DATA/ct/headsq-quarter
SM=$DATA/ct/totalsegmentator-example/example_ct_sm.nii.gz

# NIfTI: zero dimension (dim[2] at byte 44), broken magic (byte 344).
zcat "$SM" >"$OUT/good.nii"
cp "$OUT/good.nii" "$OUT/zero.nii" && printf '\000\000' | dd of="$OUT/zero.nii" bs=1 seek=44 conv=notrunc status=none
cp "$OUT/good.nii" "$OUT/magic.nii" && printf 'xx1' | dd of="$OUT/magic.nii" bs=1 seek=344 conv=notrunc status=none
"$TETDRILL" info "$OUT/good.nii" >/dev/null 2>&1 || { echo "FAIL: good.nii rejected"; fail=1; }
one_line_error "info zero dimension" "dimension 2 is 0" -- "$TETDRILL" info "$OUT/zero.nii"
one_line_error "info broken magic" "bad NIfTI magic" -- "$TETDRILL" info "$OUT/magic.nii"
one_line_error "mesh broken magic" "bad NIfTI magic" -- "$TETDRILL" mesh "$OUT/magic.nii" -o "$OUT/w/m.vtu"

# MetaImage whose raw file is truncated: info reads (and checks) the voxels as mesh does.
for k in $(seq 1 93); do cat "$HEADSQ/quarter.$k"; done | head -c 300000 >"$OUT/cut.raw"
sed 's/^ElementDataFile.*/ElementDataFile = cut.raw/' "$HEADSQ/headsq_itk.mhd" >"$OUT/cut.mhd"
one_line_error "info truncated mhd" "truncated MetaImage data" -- "$TETDRILL" info "$OUT/cut.mhd"
one_line_error "mesh truncated mhd" "truncated MetaImage data" -- "$TETDRILL" mesh "$OUT/cut.mhd" -o "$OUT/w/m.vtu"

# A VTU cut short: VTK's XML parser error becomes the one line (no VTK log lines).
head -c 700 "$DATA/vtu-reference/tetra.vtu" >"$OUT/broken.vtu"
printf 't,x,y,z\n0,0,0,0\n1,0,0,1\n' >"$OUT/p.csv"
one_line_error "drill broken vtu" "Error parsing XML" -- "$TETDRILL" drill --mesh "$OUT/broken.vtu" --path "$OUT/p.csv" --radius 1 -o "$OUT/w/d.vtu"

# DICOM: headsq raw bytes named like the slices of the philips series (another format).
DCM=$DATA/ct/philips-head-phantom-skullbase/S2030_first60
mkdir -p "$OUT/dicom"
for f in $(ls "$DCM" | grep '^I' | head -4); do cp "$DCM/$f" "$OUT/dicom/"; done
first=$(ls "$OUT/dicom" | head -1)
cp "$HEADSQ/quarter.50" "$OUT/dicom/I99990"
: >"$OUT/dicom/I99991"
one_line_error "info dicom with unreadable files" "unreadable file among the slices" -- "$TETDRILL" info "$OUT/dicom"
"$TETDRILL" info "$OUT/dicom" --skip-unreadable >"$OUT/stdout" 2>"$OUT/stderr"
rc=$?
[ $rc = 0 ] || { echo "FAIL: --skip-unreadable: exit $rc"; cat "$OUT/stderr"; fail=1; }
for f in I99990 I99991; do
  grep -q "warning: skipped unreadable file .*$f (" "$OUT/stderr" || { echo "FAIL: no warning naming $f"; cat "$OUT/stderr"; fail=1; }
done
grep -q "warning: 2 unreadable file(s) skipped" "$OUT/stderr" || { echo "FAIL: no gap report"; cat "$OUT/stderr"; fail=1; }
[ -z "$(ls -A "$OUT/w")" ] || { echo "FAIL: files left behind: $(ls -A "$OUT/w")"; fail=1; }
[ $fail = 0 ] && echo "cli_corrupt_test: all passed ($first ...)"
exit $fail
