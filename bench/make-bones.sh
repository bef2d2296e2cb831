#!/bin/bash
# The real bones of bench_erosion (--mesh philips|femur|bones|all --bone-dir DIR; README,
# "Real bones"): DIR/philips.vtu, the Philips skull-base CT meshed by `tetdrill mesh`, and
# DIR/femur.vtu, TetGen on the CGAL femur scaled to a real femur (450 mm along its longest
# extent, min corner at the origin).
#   bench/make-bones.sh DIR [TETDRILL]   (TETDRILL: the CLI, default build/release/app/cli/tetdrill)
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: bench/make-bones.sh DIR [TETDRILL]" >&2; exit 2; }
here=$(cd "$(dirname "$0")/.." && pwd)
dir=$1
tetdrill=${2:-$here/build/release/app/cli/tetdrill}
shared=$here/../shared
ct=$shared/data/ct/philips-head-phantom-skullbase/S2030_first60
femur=$shared/data/meshes/tetgentests/cgal/femur.off
for f in "$tetdrill" "$ct" "$femur"; do
  [ -e "$f" ] || { echo "bench/make-bones.sh: $f: not found" >&2; exit 1; }
done
mkdir -p "$dir"
# The OFF scaled: vertices (x - min) * 450 / longest extent; the faces as they are.
awk 'BEGIN { n = 0 }
     { sub(/#.*/, ""); if (NF == 0) next; line[++n] = $0 }
     END {
       if (line[1] != "OFF") { print "femur.off: not an OFF file" > "/dev/stderr"; exit 1 }
       split(line[2], c, " "); nv = c[1]; nf = c[2]
       for (i = 1; i <= nv; ++i) {
         split(line[2 + i], p, " ")
         for (k = 1; k <= 3; ++k) {
           v[i, k] = p[k]
           if (i == 1 || p[k] < lo[k]) lo[k] = p[k]
           if (i == 1 || p[k] > hi[k]) hi[k] = p[k]
         }
       }
       ext = 0; for (k = 1; k <= 3; ++k) if (hi[k] - lo[k] > ext) ext = hi[k] - lo[k]
       s = 450 / ext
       print "OFF"; print nv, nf, 0
       for (i = 1; i <= nv; ++i)
         printf "%.17g %.17g %.17g\n", (v[i, 1] - lo[1]) * s, (v[i, 2] - lo[2]) * s, (v[i, 3] - lo[3]) * s
       for (i = 1; i <= nf; ++i) print line[2 + nv + i]
     }' "$femur" > "$dir/femur450.off"
"$tetdrill" mesh "$dir/femur450.off" --max-tet-volume 15 -o "$dir/femur.vtu"
"$tetdrill" mesh "$ct" -o "$dir/philips.vtu"
