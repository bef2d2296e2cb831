# SPDX-License-Identifier: AGPL-3.0-or-later
# End-to-end test of `tetdrill drill` (issue 3, Command line), run as
#   cmake -DTETDRILL=<exe> -DOUT=<writable folder> -P test_cli_drill.cmake
# A good run on cube12 writes VTU/VTP/JSON whose removed volume lies within the bounds dMax allows;
# every bad input exits with code 2 and leaves no output file.
cmake_minimum_required(VERSION 3.25)
if(NOT TETDRILL OR NOT OUT)
  message(FATAL_ERROR "usage: cmake -DTETDRILL=exe -DOUT=dir -P test_cli_drill.cmake")
endif()
file(REMOVE_RECURSE "${OUT}")
file(MAKE_DIRECTORY "${OUT}")

function(fail msg)
  message(SEND_ERROR "FAIL: ${msg}")
endfunction()

# ---- good run: a ball of radius 3 at the cube's corner (5,5,5) removes one octant --------------
execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --at 5,5,5 --radius 3 --dmax 6
                        -o "${OUT}/good.vtu" --surface "${OUT}/good.vtp" --stats "${OUT}/good.json"
                RESULT_VARIABLE rc ERROR_VARIABLE err OUTPUT_VARIABLE out)
if(NOT rc EQUAL 0)
  fail("good run exited ${rc}: ${err}")
endif()
foreach(f good.vtu good.vtp good.json)
  if(NOT EXISTS "${OUT}/${f}")
    fail("good run did not write ${f}")
  endif()
endforeach()
file(GLOB leftovers "${OUT}/.*tmp*")
if(leftovers)
  fail("temporary files left behind: ${leftovers}")
endif()
file(READ "${OUT}/good.vtu" vtu LIMIT 4000)
if(NOT vtu MATCHES "<VTKFile[^>]*UnstructuredGrid" OR NOT vtu MATCHES "root_id")
  fail("good.vtu is not a VTK unstructured grid with root_id")
endif()
file(READ "${OUT}/good.vtp" vtp LIMIT 4000)
if(NOT vtp MATCHES "<VTKFile[^>]*PolyData")
  fail("good.vtp is not VTK PolyData")
endif()
file(READ "${OUT}/good.json" json)
foreach(key initial_volume_mm3 removed_volume_mm3 remaining_volume_mm3 nodes leaves
            visible_faces bytes_per_node steps)
  string(JSON v ERROR_VARIABLE jerr GET "${json}" ${key})
  if(jerr)
    fail("good.json lacks ${key}")
  endif()
  set(${key} "${v}")
endforeach()
string(JSON p99 GET "${json}" step_us p99)
string(JSON median GET "${json}" step_us median)
string(JSON p50 GET "${json}" step_us p50)
if(NOT p50 EQUAL median)  # "median" is the old spelling of p50, kept as an alias (doc/03)
  fail("step_us.p50 ${p50} differs from its alias step_us.median ${median}")
endif()
string(JSON fragments GET "${json}" fragments count)
# Incremental erosion's work per step (issue 10): a single sphere visits some nodes.
string(JSON visitedMedian ERROR_VARIABLE jerr GET "${json}" visited_nodes median)
string(JSON visitedP99 ERROR_VARIABLE jerr2 GET "${json}" visited_nodes p99)
if(jerr OR jerr2 OR visitedP99 LESS 1 OR visitedP99 LESS visitedMedian)
  fail("good.json: visited_nodes median ${visitedMedian} / p99 ${visitedP99} missing or wrong")
endif()
# The mesh's load time (wall, us): read and built before the first step, so above zero.
string(JSON loadUs ERROR_VARIABLE jerr GET "${json}" mesh_load_us)
if(jerr OR NOT loadUs GREATER 0)
  fail("good.json: mesh_load_us '${loadUs}' missing or not positive")
endif()
string(JSON units GET "${json}" units volume)
# Exact octant: (1/8)(4/3) pi 3^3 = 14.137 mm^3. Any sub-tet at dMax 6 is shorter than
# h = 1.5 * 14.14 mm / 2^6 = 0.33 mm, so (centroid rule) the removed set contains the octant of the
# ball of radius 3 - h (9.97 mm^3) and lies in the octant of radius 3 + h (19.34 mm^3).
if(removed_volume_mm3 LESS 9.97 OR removed_volume_mm3 GREATER 19.34)
  fail("removed volume ${removed_volume_mm3} outside the dMax 6 bounds [9.97, 19.34]")
endif()
if(removed_volume_mm3 LESS 13.85 OR removed_volume_mm3 GREATER 14.42)
  fail("removed volume ${removed_volume_mm3} not within 2 % of the octant 14.137")
endif()
if(initial_volume_mm3 LESS 999.999 OR initial_volume_mm3 GREATER 1000.001)
  fail("initial volume ${initial_volume_mm3} != 1000")
endif()
if(NOT steps EQUAL 1 OR NOT fragments EQUAL 1 OR NOT units STREQUAL "mm3")
  fail("steps ${steps} / fragments ${fragments} / units ${units} unexpected")
endif()
if(nodes LESS 12 OR visible_faces LESS 12 OR bytes_per_node LESS 0.5 OR p99 LESS median)
  fail("implausible counters: nodes ${nodes} faces ${visible_faces} bpn ${bytes_per_node}")
endif()

# ---- the sub-tets written above read back as a root mesh (FILE.vtu) -----------------------------
execute_process(COMMAND "${TETDRILL}" drill --mesh "${OUT}/good.vtu" --at 0,0,0 --radius 1 --dmax 1
                        -o "${OUT}/again.vtu" --stats "${OUT}/again.json"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  fail("re-drilling good.vtu exited ${rc}: ${err}")
else()
  file(READ "${OUT}/again.json" ajson)
  string(JSON again_initial GET "${ajson}" initial_volume_mm3)
  # Same material: the first 7 characters (e.g. 985.864) of both volumes agree.
  string(SUBSTRING "${again_initial}" 0 7 a7)
  string(SUBSTRING "${remaining_volume_mm3}" 0 7 r7)
  if(NOT a7 STREQUAL r7)
    fail("good.vtu holds ${again_initial} mm^3 but the run left ${remaining_volume_mm3}")
  endif()
endif()

# ---- a tool path CSV ---------------------------------------------------------------------------
file(WRITE "${OUT}/path.csv" "t,x,y,z\n0,-3,0,4.5\n0.5,0,0,4.5\n1.0,3,0,4.5\n")
execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --path "${OUT}/path.csv" --radius 1
                        --dmax 4 --out "${OUT}/path.vtu" --stats "${OUT}/path.json"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS "${OUT}/path.vtu")
  fail("path run exited ${rc}: ${err}")
else()
  file(READ "${OUT}/path.json" pjson)
  string(JSON premoved GET "${pjson}" removed_volume_mm3)
  # A groove 6 mm long, 1.5 mm deep under the top face: well above 0, well below the full capsule.
  if(premoved LESS 3.0 OR premoved GREATER 23.0)
    fail("path run removed ${premoved} mm^3")
  endif()
endif()

# The same path with the shaft given (the handpiece turned 35 degrees about +y): the shaft never
# erodes, so the mesh is the same byte for byte.
file(WRITE "${OUT}/path_q.csv"
     "t,x,y,z,qw,qx,qy,qz\n0,-3,0,4.5,0.953717,0,0.300706,0\n0.5,0,0,4.5,1,0,0,0\n1.0,3,0,4.5,1,0,0,0\n")
execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --path "${OUT}/path_q.csv" --radius 1
                        --dmax 4 --out "${OUT}/path_q.vtu"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  fail("path with qw,qx,qy,qz exited ${rc}: ${err}")
else()
  file(SHA256 "${OUT}/path.vtu" h_plain)
  file(SHA256 "${OUT}/path_q.vtu" h_q)
  if(NOT h_plain STREQUAL h_q)
    fail("the shaft columns changed the drilled mesh")
  endif()
endif()

# ---- --threads: the same VTU, byte for byte, on 1, 3 and auto threads (issue 10) -------------
file(WRITE "${OUT}/zig.csv" "t,x,y,z\n0,-4,-3,4.6\n0.5,3,-1,4.2\n1.0,-3,1,4.4\n1.5,4,3,3.8\n2.0,0,0,4.9\n")
foreach(n 1 3 auto)
  execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --path "${OUT}/zig.csv" --radius 1.2
                          --dmax 5 --threads ${n} --out "${OUT}/zig${n}.vtu" --stats "${OUT}/zig${n}.json"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    fail("--threads ${n} exited ${rc}: ${err}")
  endif()
endforeach()
file(SHA256 "${OUT}/zig1.vtu" h1)
file(SHA256 "${OUT}/zig3.vtu" h3)
if(NOT h1 STREQUAL h3)
  fail("--threads 3 wrote a different VTU than --threads 1")
endif()
file(READ "${OUT}/zig3.json" zjson)
string(JSON zthreads GET "${zjson}" parameters threads)
if(NOT zthreads EQUAL 3)
  fail("stats parameters.threads is ${zthreads}, not 3")
endif()
# The default, auto: 2 threads where the machine has at least 4 hardware threads, else 1.
file(SHA256 "${OUT}/zigauto.vtu" hauto)
file(READ "${OUT}/zigauto.json" ajson)
string(JSON athreads GET "${ajson}" parameters threads)
cmake_host_system_information(RESULT ncpu QUERY NUMBER_OF_LOGICAL_CORES)
if(NOT hauto STREQUAL h1 OR NOT (athreads EQUAL 1 OR athreads EQUAL 2)
   OR (ncpu GREATER_EQUAL 4 AND NOT athreads EQUAL 2) OR (ncpu LESS_EQUAL 2 AND NOT athreads EQUAL 1))
  fail("--threads auto: ${athreads} thread(s) on ${ncpu} logical cores, or another VTU")
endif()

# ---- fragments: a raster cut (radius 0.7) along the plane x+y+z = 10.5 frees the corner chip,
# about (15 - 10.5 - 0.7*sqrt(3))^3 / 6 = 5.9 mm^3; --min-fragment deletes it ---------------------
string(CONCAT chip_csv
  "t,x,y,z\n"
  "0.000,-1.519098,4.844863,7.174235\n"
  "1.000,4.844863,-1.519098,7.174235\n"
  "2.000,5.048987,-1.314974,6.765986\n"
  "3.000,-1.314974,5.048987,6.765986\n"
  "4.000,-1.110850,5.253111,6.357738\n"
  "5.000,5.253111,-1.110850,6.357738\n"
  "6.000,5.457236,-0.906725,5.949490\n"
  "7.000,-0.906725,5.457236,5.949490\n"
  "8.000,-0.702601,5.661360,5.541241\n"
  "9.000,5.661360,-0.702601,5.541241\n"
  "10.000,5.865484,-0.498477,5.132993\n"
  "11.000,-0.498477,5.865484,5.132993\n"
  "12.000,-0.294353,6.069608,4.724745\n"
  "13.000,6.069608,-0.294353,4.724745\n"
  "14.000,6.273732,-0.090229,4.316497\n"
  "15.000,-0.090229,6.273732,4.316497\n"
  "16.000,0.113895,6.477856,3.908248\n"
  "17.000,6.477856,0.113895,3.908248\n"
  "18.000,6.681981,0.318019,3.500000\n"
  "19.000,0.318019,6.681981,3.500000\n"
  "20.000,0.522144,6.886105,3.091752\n"
  "21.000,6.886105,0.522144,3.091752\n"
  "22.000,7.090229,0.726268,2.683503\n"
  "23.000,0.726268,7.090229,2.683503\n"
  "24.000,0.930392,7.294353,2.275255\n"
  "25.000,7.294353,0.930392,2.275255\n"
  "26.000,7.498477,1.134516,1.867007\n"
  "27.000,1.134516,7.498477,1.867007\n"
  "28.000,1.338640,7.702601,1.458759\n"
  "29.000,7.702601,1.338640,1.458759\n"
  "30.000,7.906725,1.542764,1.050510\n"
  "31.000,1.542764,7.906725,1.050510\n"
  "32.000,1.746889,8.110850,0.642262\n"
  "33.000,8.110850,1.746889,0.642262\n"
  "34.000,8.314974,1.951013,0.234014\n"
  "35.000,1.951013,8.314974,0.234014\n"
  "36.000,2.155137,8.519098,-0.174235\n"
  "37.000,8.519098,2.155137,-0.174235\n")
file(WRITE "${OUT}/chip.csv" "${chip_csv}")
foreach(minfrag 0 10)
  execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --path "${OUT}/chip.csv" --radius 0.7
                          --dmax 5 --min-fragment ${minfrag} -o "${OUT}/chip${minfrag}.vtu"
                          --stats "${OUT}/chip${minfrag}.json"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    fail("chip run (--min-fragment ${minfrag}) exited ${rc}: ${err}")
    continue()
  endif()
  file(READ "${OUT}/chip${minfrag}.json" cjson)
  string(JSON count GET "${cjson}" fragments count)
  string(JSON deleted GET "${cjson}" fragments deleted_volume_mm3)
  if(minfrag EQUAL 0)
    string(JSON chip GET "${cjson}" fragments volumes_mm3 1)
    if(NOT count EQUAL 2 OR chip LESS 4.5 OR chip GREATER 7.5 OR NOT deleted EQUAL 0)
      fail("chip: ${count} fragments, second ${chip} mm^3, deleted ${deleted}")
    endif()
  elseif(NOT count EQUAL 1 OR deleted LESS 4.5 OR deleted GREATER 7.5)
    fail("chip with --min-fragment 10: ${count} fragments, deleted ${deleted} mm^3")
  endif()
endforeach()

# ---- bad input: exit 2, nothing written --------------------------------------------------------
file(WRITE "${OUT}/bad.csv" "t,x,y,z\n0,1,2\n")
file(WRITE "${OUT}/nan.csv" "t,x,y,z\n0,1,nan,3\n")
# The shaft columns of device scripts, by their rules: all four, unit length, not with dx,dy,dz.
file(WRITE "${OUT}/q3.csv" "t,x,y,z,qw,qx,qy\n0,1,2,3,1,0,0\n")
file(WRITE "${OUT}/qlong.csv" "t,x,y,z,qw,qx,qy,qz\n0,1,2,3,1,0,0,0\n1,1,2,3,1,1,0,0\n")
file(WRITE "${OUT}/qmixed.csv" "t,x,y,z,dx,dy,dz,qw,qx,qy,qz\n0,1,2,3,0,0,1,1,0,0,0\n")
file(WRITE "${OUT}/garbage.vtu" "this is not a VTK file\n")
# name|arguments (split like a shell command line)
set(cases
  "radius_zero|--mesh cube12 --at 1,2,3 --radius 0"
  "radius_negative|--mesh cube12 --at 1,2,3 --radius -1"
  "radius_nan|--mesh cube12 --at 1,2,3 --radius nan"
  "dmax_high|--mesh cube12 --at 1,2,3 --radius 1 --dmax 21"
  "dmax_negative|--mesh cube12 --at 1,2,3 --radius 1 --dmax -1"
  "dmax_nan|--mesh cube12 --at 1,2,3 --radius 1 --dmax nan"
  "both_tools|--mesh cube12 --at 1,2,3 --path ${OUT}/path.csv --radius 1"
  "no_tool|--mesh cube12 --radius 1"
  "at_two_numbers|--mesh cube12 --at 1,2 --radius 1"
  "at_nan|--mesh cube12 --at 1,nan,3 --radius 1"
  "unknown_mesh|--mesh ${OUT}/missing.vtu --at 1,2,3 --radius 1"
  "garbage_mesh|--mesh ${OUT}/garbage.vtu --at 1,2,3 --radius 1"
  "malformed_csv|--mesh cube12 --path ${OUT}/bad.csv --radius 1"
  "nan_csv|--mesh cube12 --path ${OUT}/nan.csv --radius 1"
  "quaternion_three_columns|--mesh cube12 --path ${OUT}/q3.csv --radius 1"
  "quaternion_not_unit|--mesh cube12 --path ${OUT}/qlong.csv --radius 1"
  "quaternion_and_direction|--mesh cube12 --path ${OUT}/qmixed.csv --radius 1"
  "missing_csv|--mesh cube12 --path ${OUT}/none.csv --radius 1"
  "min_fragment_negative|--mesh cube12 --at 1,2,3 --radius 1 --min-fragment -1"
  "amin_negative|--mesh cube12 --at 1,2,3 --radius 1 --amin -0.5"
  "threads_zero|--mesh cube12 --at 1,2,3 --radius 1 --threads 0"
  "threads_high|--mesh cube12 --at 1,2,3 --radius 1 --threads 65"
  "threads_fraction|--mesh cube12 --at 1,2,3 --radius 1 --threads 1.5"
  "threads_word|--mesh cube12 --at 1,2,3 --radius 1 --threads many"
)
foreach(c IN LISTS cases)
  string(FIND "${c}" "|" bar)
  string(SUBSTRING "${c}" 0 ${bar} name)
  math(EXPR bar "${bar} + 1")
  string(SUBSTRING "${c}" ${bar} -1 argline)
  separate_arguments(parts UNIX_COMMAND "${argline}")
  execute_process(COMMAND "${TETDRILL}" drill ${parts} -o "${OUT}/bad_${name}.vtu"
                          --surface "${OUT}/bad_${name}.vtp" --stats "${OUT}/bad_${name}.json"
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 2)
    fail("${name}: exit code ${rc} instead of 2 (${err})")
  endif()
  file(GLOB written "${OUT}/bad_${name}.*" "${OUT}/.bad_${name}*")
  if(written)
    fail("${name}: output written on bad input: ${written}")
  endif()
  string(STRIP "${err}" err)
  string(FIND "${err}" "\n" nl)
  if(NOT nl EQUAL -1 OR NOT err MATCHES "error")
    fail("${name}: expected a one-line error, got '${err}'")
  endif()
endforeach()
# A wrong output extension is bad input too.
execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --at 1,2,3 --radius 1
                        -o "${OUT}/bad_ext.txt" RESULT_VARIABLE rc ERROR_QUIET)
if(NOT rc EQUAL 2 OR EXISTS "${OUT}/bad_ext.txt")
  fail("bad output extension: exit ${rc}")
endif()

# ---- --smooth-surface (issue 16): the issue's ball, no --out needed; exact and smooth differ ----
execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --at 0.3,-0.2,0.1 --radius 2 --dmax 5
                        --smooth-surface "${OUT}/ball.vtp" --surface "${OUT}/ball_exact.stl"
                        --stats "${OUT}/ball.json"
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 0 OR NOT EXISTS "${OUT}/ball.vtp" OR NOT EXISTS "${OUT}/ball_exact.stl")
  fail("--smooth-surface run exited ${rc}: ${err}")
else()
  file(READ "${OUT}/ball.vtp" vtp LIMIT 4000)
  if(NOT vtp MATCHES "<VTKFile[^>]*PolyData")
    fail("ball.vtp is not VTK PolyData")
  endif()
  file(READ "${OUT}/ball.json" stats)
  string(JSON moved GET "${stats}" smooth_surface moved_vertices)
  if(moved LESS 100)
    fail("--smooth-surface moved only ${moved} vertices")
  endif()
  # The ball has touching and crossing sheets before the separation step and none after it
  # (the brute-force oracle in tests/core checks the same surface pair by pair).
  string(JSON before GET "${stats}" smooth_surface self_contacts_before_separation)
  string(JSON left GET "${stats}" smooth_surface self_contacts_at_end)
  string(JSON back GET "${stats}" smooth_surface vertices_moved_back)
  if(before LESS 1 OR NOT left EQUAL 0 OR back LESS 1)
    fail("--smooth-surface separation: ${before} contacts before, ${left} after, ${back} moved back")
  endif()
endif()
foreach(args "--smooth-surface;${OUT}/bad_smooth.obj" "--smooth-surface;${OUT}/bad_same.vtp;--surface;${OUT}/bad_same.vtp")
  execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --at 1,2,3 --radius 1 ${args}
                  RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 2 OR EXISTS "${OUT}/bad_smooth.obj" OR EXISTS "${OUT}/bad_same.vtp")
    fail("bad --smooth-surface (${args}): exit ${rc} (${err})")
  endif()
endforeach()
execute_process(COMMAND "${TETDRILL}" drill --mesh cube12 --at 1,2,3 --radius 1
                RESULT_VARIABLE rc ERROR_VARIABLE err)
if(NOT rc EQUAL 2 OR NOT err MATCHES "at least one of --out")
  fail("no output at all: exit ${rc} (${err})")
endif()
