// SPDX-License-Identifier: AGPL-3.0-or-later
// Erosion benchmark (issue 3, Performance): a 10 s stroke at 5 mm/s with a 2 mm burr sampled at
// 1 kHz, consumed by the erosion loop one capsule per `--step-ms` samples, on cube12 (dMax 7) and
// on a >= 100k-tet jittered Kuhn box 45 mm long (dMax giving ~50 um sub-tets). Side by side on the
// same root mesh and stroke: whole-tet removal and a voxel grid of the same memory, each scored
// against the exact swept volume. Prints one JSON document on stdout; never fails on timing.
//
// The erosion loop consumes the 1 kHz samples at its own rate, as the paper's collision thread
// does (issue 3 allows it): each step erodes the capsule swept since its previous step, so a
// longer step erodes the same material with fewer, larger capsules. --sweep times the erosion
// alone at 2, 5, 10 and 20 ms steps (wall and CPU real-time factors), without the comparisons.
//
// Real bones (bench_bones.h): philips.vtu and femur.vtu from --bone-dir (default ./bones), scored
// against the swept capsules clipped by the mesh; the voxel grid covers the mesh's bounding box.
//
//   bench_erosion [--mesh cube12|box|philips|femur|bones|all|none] [--bone-dir DIR]
//                 [--step-ms N] [--threads N] [--box-cells NX] [--sweep]
//                 [--stroke-s S]   (S < 10: erode only the first S seconds, for profiling)
//                 [--mesh-file MESH.vtu [--dmax D]]...  (more meshes, scored as bones)
// --threads N: erosion threads (default 1; --sweep runs 1 and 2).
// Each run also reports core_round_trip_us, the cache-line round trip between two threads just
// before and after its erosion (round_trip.h): which of the dev VM's modes it ran in.
#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <numbers>
#include <sstream>
#include <string>
#include <unordered_set>
#include <vector>

#include "bench_bones.h"
#include "erosion_reference.h"
#include "oracle_geometry.h"
#include "round_trip.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/core/tet_mesh.h"

namespace {

using tetdrill::core::Capsule;
using tetdrill::core::Vec3;
using namespace tetdrill::oracle;  // NOLINT: vector helpers and distances
using Clock = std::chrono::steady_clock;
using namespace tetdrill::bench;  // NOLINT: the exact references (erosion_reference.h)

constexpr double kRadius = 1.0;  // mm (2 mm burr)

double seconds(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/// CPU time of this process (the machine may be shared: wall time alone can mislead).
double cpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

double peakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_maxrss) / 1024.0;  // Linux: kilobytes
}

struct Percentiles {
  double p50 = 0, p99 = 0, max = 0;
};
Percentiles percentiles(std::vector<double> us) {
  Percentiles p;
  if (us.empty()) return p;
  std::sort(us.begin(), us.end());
  p.p50 = tetdrill::core::percentileOfSorted(us, 0.5);
  p.p99 = tetdrill::core::percentileOfSorted(us, 0.99);
  p.max = us.back();
  return p;
}

/// The cache-line round trip between two threads now (round_trip.h, at most 20 ms of it), as a
/// JSON value: the dev VM's second core has a fast and a slow mode, and which one a run had
/// decides what its 2-thread numbers mean. null when the process may use
/// only one CPU (`taskset -c 1`).
std::string roundTripJson() {
  const auto us = tetdrill::bench::coreRoundTripUs(20000, std::chrono::milliseconds(20));
  if (!us) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", *us);
  return buf;
}

/// The case's mesh eroded by `caps` one step each, timed per step (us), in wall and CPU seconds,
/// with the cache-line round trip just before and just after (roundTripJson).
struct TimedErosion {
  tetdrill::core::HierarchicalMesh hm;
  std::vector<double> us, visited;      // visited: nodes each step tested (incremental erosion)
  std::vector<double> erased, refined;  // nodes each step erased and refined (its real work)
  double wallS = 0, cpuS = 0;
  std::string roundTripBefore, roundTripAfter;
  TimedErosion(const Case& c, const std::vector<Capsule>& caps, int threads)
      : hm(c.mesh, [&] {
          tetdrill::core::ErosionParams params;
          params.dMax = c.dMax;
          params.threads = threads;
          return params;
        }()) {
    us.reserve(caps.size());
    roundTripBefore = roundTripJson();
    const double cpu0 = cpuSeconds();
    const auto t0 = Clock::now();
    for (const auto& cap : caps) {
      const auto a = Clock::now();
      const tetdrill::core::StepResult res = hm.erode(cap);
      us.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
      visited.push_back(static_cast<double>(res.visitedNodes));
      erased.push_back(static_cast<double>(res.erasedNodes));
      refined.push_back(static_cast<double>(res.refinedNodes));
    }
    wallS = seconds(t0, Clock::now());
    cpuS = cpuSeconds() - cpu0;
    roundTripAfter = roundTripJson();
  }
};

/// The corners of the visible triangles of a cut (not on the mesh's original surface).
class CutCorners : public tetdrill::core::VisibleTriangleSink {
 public:
  std::vector<Vec3> corners;
  void add(const tetdrill::core::VisibleTriangle& t) override {
    if (t.onBoundary) return;
    corners.insert(corners.end(), t.corners.begin(), t.corners.end());
  }
};

void printMethod(const char* name, double seconds, std::size_t steps, const Percentiles& p,
                 double removed, double reference, const SurfaceError& se, const char* extra,
                 bool last) {
  std::printf(
      "    \"%s\": {\"erode_s\": %.4f, \"steps_per_s\": %.1f, \"real_time_factor\": %.3f, "
      "\"step_us\": {\"p50\": %.2f, \"p99\": %.2f, \"max\": %.2f, \"median\": %.2f}, "
      "\"removed_mm3\": %.5f, "
      "\"volume_error_rel\": %.6f, \"surface_rms_mm\": %.6f, \"surface_max_mm\": %.6f, "
      "\"cavity_vertices\": %zu%s}%s\n",
      name, seconds, steps / seconds, kDuration / seconds, p.p50, p.p99, p.max, p.p50, removed,
      (removed - reference) / reference, se.rms, se.max, se.vertices, extra, last ? "" : ",");
}

void runCase(const Case& c, int stepMs, int threads, bool lastCase) {
  // Step capsules: the chord swept since the previous step (nothing between samples is skipped).
  std::vector<Capsule> caps;
  std::vector<Vec3> chordPts{c.stroke.front()};
  for (std::size_t k = stepMs; k < c.stroke.size(); k += stepMs) {
    caps.push_back({c.stroke[k - stepMs], c.stroke[k], kRadius});
    chordPts.push_back(c.stroke[k]);
  }
  // Distances to the swept surface use chords of at most 25 um (every few step points): on these
  // strokes (curvature radius >= 2 mm) that moves the surface by < 0.04 um.
  const double chordLen = kSpeed * stepMs / kSampleHz;
  const auto stride = static_cast<std::size_t>(std::max(1.0, std::floor(0.025 / chordLen)));
  std::vector<Vec3> coarse;
  for (std::size_t i = 0; i < chordPts.size(); i += stride) coarse.push_back(chordPts[i]);
  if (coarse.back() != chordPts.back()) coarse.push_back(chordPts.back());
  const PolylineDistance dist(coarse, kRadius + 0.2, 0.3);

  // TetDrill.
  TimedErosion td(c, caps, threads);
  auto& hm = td.hm;
  const std::vector<double>& us = td.us;
  const double tdSeconds = td.wallS;
  const double tdCpu = td.cpuS;
  const double rssAfterTetDrill = peakRssMb();

  // Exact reference: the swept volume inside the material box.
  const auto tr0 = Clock::now();
  Vec3 qlo = c.lo;
  double ext = 0;
  for (int d = 0; d < 3; ++d) ext = std::max(ext, c.hi[d] - c.lo[d]);
  // A bone: the swept capsules clipped by the mesh, over the stroke's box (within the mesh's).
  std::unique_ptr<BoneRegion> bone;
  if (c.bone) {
    Vec3 rlo = c.stroke.front(), rhi = rlo;
    for (const Vec3& q : c.stroke)
      for (int d = 0; d < 3; ++d) {
        rlo[d] = std::min(rlo[d], q[d] - kRadius - 0.1);
        rhi[d] = std::max(rhi[d], q[d] + kRadius + 0.1);
      }
    for (int d = 0; d < 3; ++d) {
      rlo[d] = std::max(rlo[d], c.lo[d]);
      rhi[d] = std::min(rhi[d], c.hi[d]);
    }
    bone = std::make_unique<BoneRegion>(c.mesh, rlo, rhi, 0.3);
  }
  const double reference = bone ? sweptVolumeInBone(dist, kRadius, *bone, 0.012)
                                : sweptVolumeIn(dist, kRadius, c.lo, c.hi, qlo, ext, 0.012);
  const double refSeconds = seconds(tr0, Clock::now());

  const auto st = hm.stats();
  const double tdRemoved = hm.initialVolumeMm3() - hm.remainingVolumeMm3();
  const auto surf = hm.visibleSurface();
  std::vector<Vec3> tdVerts;
  if (bone) {
    // The cut's triangles: those not on the bone's original surface.
    CutCorners sink;
    for (std::uint32_t r = 0; r < c.mesh.numTets(); ++r) {
      hm.forEachVisibleTriangle(r, tetdrill::core::kAllRenderCells, sink);
    }
    tdVerts = std::move(sink.corners);
  } else {
    for (const auto& t : surf.triangles) {
      const Vec3 a = surfacePoint(surf, t[0]), b = surfacePoint(surf, t[1]),
                 cc = surfacePoint(surf, t[2]);
      if (onBoxBoundary(a, b, cc, c.lo, c.hi)) continue;
      tdVerts.insert(tdVerts.end(), {a, b, cc});
    }
  }
  const SurfaceError tdErr = surfaceError(uniquePoints(std::move(tdVerts)), dist, kRadius);

  // Whole-tet removal: delete every root tet the capsule touches.
  const auto& mesh = c.mesh;
  const auto adj = tetdrill::core::buildAdjacency(mesh);
  std::vector<std::array<Vec3, 4>> rootV(mesh.numTets());
  for (std::size_t t = 0; t < mesh.numTets(); ++t)
    for (int k = 0; k < 4; ++k) rootV[t][k] = mesh.point(mesh.tets[t][k]);
  tetdrill::core::SubTetMesh rootsAsSub;  // reuse the oracle's grid for candidate lookup
  rootsAsSub.points = mesh.points;
  rootsAsSub.tets = mesh.tets;
  rootsAsSub.depth.assign(mesh.numTets(), 0);
  const SubTetIndex rootIdx(rootsAsSub);
  std::vector<char> gone(mesh.numTets(), 0);
  std::vector<double> wtUs;
  double wtRemoved = 0.0;
  const auto w0 = Clock::now();
  for (const auto& cap : caps) {
    const auto a = Clock::now();
    Vec3 blo{}, bhi{};
    for (int d = 0; d < 3; ++d) {
      blo[d] = std::min(cap.a[d], cap.b[d]) - cap.radius;
      bhi[d] = std::max(cap.a[d], cap.b[d]) + cap.radius;
    }
    rootIdx.forEachNear(blo, bhi, [&](std::uint32_t t) {
      if (gone[t] || segmentTetDistance(cap.a, cap.b, rootV[t]) >= cap.radius) return;
      gone[t] = 1;
      wtRemoved += std::abs(
          tetdrill::core::signedVolume(rootV[t][0], rootV[t][1], rootV[t][2], rootV[t][3]));
    });
    wtUs.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  const double wtSeconds = seconds(w0, Clock::now());
  std::vector<Vec3> wtVerts;
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    if (gone[t]) continue;
    for (int f = 0; f < 4; ++f) {
      const auto& e = adj.faces[t][f];
      if (e.tet == tetdrill::core::kNoTet || !gone[e.tet]) continue;
      for (int k = 0; k < 4; ++k)
        if (k != f) wtVerts.push_back(rootV[t][k]);
    }
  }
  const SurfaceError wtErr = surfaceError(uniquePoints(std::move(wtVerts)), dist, kRadius);

  // Voxel grid with the memory TetDrill used (hierarchies + root points and tets), 1 byte per
  // voxel (a density value, as voxel drilling simulators store), aligned with the box.
  const double budget =
      static_cast<double>(st.bytes) + static_cast<double>(mesh.points.size() * sizeof(double) +
                                                          mesh.tets.size() * sizeof(mesh.tets[0]));
  const double boxVol = (c.hi[0] - c.lo[0]) * (c.hi[1] - c.lo[1]) * (c.hi[2] - c.lo[2]);
  const double vs0 = std::cbrt(boxVol / budget);
  std::array<int, 3> n{};
  std::array<double, 3> vs{};
  for (int d = 0; d < 3; ++d) {
    n[d] = std::max(1, static_cast<int>(std::round((c.hi[d] - c.lo[d]) / vs0)));
    vs[d] = (c.hi[d] - c.lo[d]) / n[d];
  }
  // 255: bone, 0: no bone (outside a bone mesh), 1: removed.
  constexpr std::uint8_t kBone = 255, kAir = 0, kRemoved = 1;
  std::vector<std::uint8_t> vox(static_cast<std::size_t>(n[0]) * n[1] * n[2], kBone);
  auto vid = [&](int i, int j, int k) {
    return (static_cast<std::size_t>(k) * n[1] + j) * n[0] + i;
  };
  if (bone) {
    // Voxels whose centre is in the bone, within the stroke's region (the rest is never reached:
    // it keeps the bone value).
    std::array<int, 3> b0{}, b1{};
    for (int d = 0; d < 3; ++d) {
      b0[d] = std::max(0, static_cast<int>(std::floor((bone->lo()[d] - c.lo[d]) / vs[d])) - 1);
      b1[d] =
          std::min(n[d] - 1, static_cast<int>(std::floor((bone->hi()[d] - c.lo[d]) / vs[d])) + 1);
    }
    for (int k = b0[2]; k <= b1[2]; ++k)
      for (int j = b0[1]; j <= b1[1]; ++j)
        for (int i = b0[0]; i <= b1[0]; ++i) {
          const Vec3 p{c.lo[0] + (i + 0.5) * vs[0], c.lo[1] + (j + 0.5) * vs[1],
                       c.lo[2] + (k + 0.5) * vs[2]};
          if (!bone->inside(p)) vox[vid(i, j, k)] = kAir;
        }
  }
  std::vector<double> vxUs;
  std::size_t vxRemovedCount = 0;
  const auto v0 = Clock::now();
  for (const auto& cap : caps) {
    const auto a = Clock::now();
    std::array<int, 3> i0{}, i1{};
    for (int d = 0; d < 3; ++d) {
      i0[d] = std::max(0, static_cast<int>(std::floor(
                              (std::min(cap.a[d], cap.b[d]) - cap.radius - c.lo[d]) / vs[d])));
      i1[d] = std::min(
          n[d] - 1, static_cast<int>(
                        std::floor((std::max(cap.a[d], cap.b[d]) + cap.radius - c.lo[d]) / vs[d])));
    }
    for (int k = i0[2]; k <= i1[2]; ++k)
      for (int j = i0[1]; j <= i1[1]; ++j)
        for (int i = i0[0]; i <= i1[0]; ++i) {
          auto& v = vox[vid(i, j, k)];
          if (v != kBone) continue;
          const Vec3 p{c.lo[0] + (i + 0.5) * vs[0], c.lo[1] + (j + 0.5) * vs[1],
                       c.lo[2] + (k + 0.5) * vs[2]};
          if (pointSegmentDistance(p, cap.a, cap.b) < cap.radius) {
            v = kRemoved;
            ++vxRemovedCount;
          }
        }
    vxUs.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  const double vxSeconds = seconds(v0, Clock::now());
  const std::string roundTripAfterVoxels = roundTripJson();
  const double vxRemoved = static_cast<double>(vxRemovedCount) * vs[0] * vs[1] * vs[2];
  std::vector<Vec3> vxVerts;
  for (int k = 0; k < n[2]; ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        if (vox[vid(i, j, k)] != kBone) continue;
        const std::array<int, 3> ijk{i, j, k};
        for (int d = 0; d < 3; ++d)
          for (int s = -1; s <= 1; s += 2) {
            std::array<int, 3> q = ijk;
            q[d] += s;
            if (q[d] < 0 || q[d] >= n[d] || vox[vid(q[0], q[1], q[2])] != kRemoved) continue;
            // The face between kept voxel ijk and removed voxel q: its 4 corners.
            const int fd = s > 0 ? ijk[d] + 1 : ijk[d];
            const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
            for (int u = 0; u <= 1; ++u)
              for (int w = 0; w <= 1; ++w) {
                Vec3 p{};
                p[d] = c.lo[d] + fd * vs[d];
                p[d1] = c.lo[d1] + (ijk[d1] + u) * vs[d1];
                p[d2] = c.lo[d2] + (ijk[d2] + w) * vs[d2];
                vxVerts.push_back(p);
              }
          }
      }
  const SurfaceError vxErr = surfaceError(uniquePoints(std::move(vxVerts)), dist, kRadius);

  double finestEdge = 0.0;
  for (const auto& t : mesh.tets) {
    double e = 0.0;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) e += norm(sub(mesh.point(t[i]), mesh.point(t[j])));
    finestEdge += e / 6.0;
  }
  finestEdge = finestEdge / static_cast<double>(mesh.numTets()) / std::pow(2.0, c.dMax);

  std::printf(
      "  {\n    \"mesh\": \"%s\", \"root_tets\": %zu, \"dmax\": %d, \"threads\": %d, "
      "\"mean_finest_edge_mm\": %.5f,\n    \"core_round_trip_us\": {\"before_tetdrill\": %s, "
      "\"after_tetdrill\": %s, \"after_voxels\": %s},\n",
      c.name.c_str(), mesh.numTets(), c.dMax, threads, finestEdge, td.roundTripBefore.c_str(),
      td.roundTripAfter.c_str(), roundTripAfterVoxels.c_str());
  std::printf(
      "    \"stroke\": {\"duration_s\": %.1f, \"speed_mm_s\": %.1f, \"radius_mm\": %.2f, "
      "\"samples\": %zu, \"step_ms\": %d, \"steps\": %zu},\n",
      kDuration, kSpeed, kRadius, c.stroke.size(), stepMs, caps.size());
  std::printf(
      "    \"reference\": {\"swept_volume_in_material_mm3\": %.5f, \"method\": "
      "\"adaptive octree, cells <= 12 um%s\", \"seconds\": %.2f},\n",
      reference, bone ? ", clipped by the mesh" : "", refSeconds);
  char extra[512];
  std::snprintf(
      extra, sizeof extra,
      ", \"nodes\": %llu, \"leaves\": %llu, \"visible_faces\": %llu, \"bytes\": %llu, "
      "\"bytes_per_node\": %.3f, \"peak_rss_mb\": %.1f, \"erode_cpu_s\": %.3f",
      static_cast<unsigned long long>(st.nodes), static_cast<unsigned long long>(st.leaves),
      static_cast<unsigned long long>(st.visibleFaces), static_cast<unsigned long long>(st.bytes),
      st.bytesPerNode, rssAfterTetDrill, tdCpu);
  printMethod("tetdrill", tdSeconds, caps.size(), percentiles(us), tdRemoved, reference, tdErr,
              extra, false);
  std::size_t goneCount = 0;
  for (char g : gone) goneCount += g ? 1 : 0;
  std::snprintf(extra, sizeof extra, ", \"removed_tets\": %zu", goneCount);
  printMethod("whole_tet", wtSeconds, caps.size(), percentiles(wtUs), wtRemoved, reference, wtErr,
              extra, false);
  std::snprintf(extra, sizeof extra,
                ", \"voxels\": [%d, %d, %d], \"voxel_mm\": %.5f, \"budget_bytes\": %.0f", n[0],
                n[1], n[2], vs[0], budget);
  printMethod("voxel_same_memory", vxSeconds, caps.size(), percentiles(vxUs), vxRemoved, reference,
              vxErr, extra, false);
  std::printf("    \"tetdrill_rms_over_whole_tet_rms\": %.4f, \"peak_rss_mb\": %.1f\n  }%s\n",
              tdErr.rms / wtErr.rms, peakRssMb(), lastCase ? "" : ",");
  std::fflush(stdout);
}

/// Erosion alone, one capsule per stepMs samples over the first strokeS seconds: one JSON object.
void runErosionOnly(const Case& c, int stepMs, double strokeS, int threads, bool last) {
  const auto samples = static_cast<std::size_t>(std::min(kDuration, strokeS) * kSampleHz);
  std::vector<Capsule> caps;
  for (std::size_t k = stepMs; k <= samples && k < c.stroke.size(); k += stepMs) {
    caps.push_back({c.stroke[k - stepMs], c.stroke[k], kRadius});
  }
  TimedErosion td(c, caps, threads);
  auto& hm = td.hm;
  const std::vector<double>& us = td.us;
  const double wall = td.wallS;
  const double cpu = td.cpuS;
  const double strokeSeconds = static_cast<double>(caps.size() * stepMs) / kSampleHz;
  const Percentiles p = percentiles(us);
  const auto st = hm.stats();
  // FNV-1a of the saved session: equal hashes mean bit-identical hierarchies (optimisations of the
  // engine must not change it).
  std::ostringstream session;
  hm.save(session);
  std::uint64_t hash = 1469598103934665603ull;
  for (const char ch : session.str())
    hash = (hash ^ static_cast<unsigned char>(ch)) * 1099511628211ull;
  std::printf(
      "  {\"mesh\": \"%s\", \"root_tets\": %zu, \"dmax\": %d, \"threads\": %d, \"step_ms\": %d, "
      "\"steps\": %zu, "
      "\"stroke_s\": %.3f, \"erode_wall_s\": %.4f, \"erode_cpu_s\": %.4f, "
      "\"real_time_factor_wall\": %.3f, \"real_time_factor_cpu\": %.3f, "
      "\"step_us\": {\"p50\": %.2f, \"p99\": %.2f, \"max\": %.2f, \"median\": %.2f}, "
      "\"removed_mm3\": %.6f, "
      "\"visited_nodes_p50\": %.0f, \"erased_nodes_p50\": %.0f, \"refined_nodes_p50\": %.0f, "
      "\"nodes\": %llu, \"bytes_per_node\": %.3f, \"state_hash\": \"%016llx\", "
      "\"core_round_trip_us\": {\"before\": %s, \"after\": %s}}%s\n",
      c.name.c_str(), c.mesh.numTets(), c.dMax, threads, stepMs, caps.size(), strokeSeconds, wall,
      cpu, strokeSeconds / wall, strokeSeconds / cpu, p.p50, p.p99, p.max, p.p50,
      hm.initialVolumeMm3() - hm.remainingVolumeMm3(), percentiles(td.visited).p50,
      percentiles(td.erased).p50, percentiles(td.refined).p50,
      static_cast<unsigned long long>(st.nodes), st.bytesPerNode,
      static_cast<unsigned long long>(hash), td.roundTripBefore.c_str(), td.roundTripAfter.c_str(),
      last ? "" : ",");
  std::fflush(stdout);
}

Case cube12Case() {
  Case c;
  c.name = "cube12";
  c.mesh = tetdrill::core::makeCube12(10.0);
  c.lo = {-5, -5, -5};
  c.hi = {5, 5, 5};
  c.dMax = 7;
  // A Lissajous stroke under the top face, slowly going deeper; the burr breaks the surface at
  // first and crosses its own groove several times.
  c.stroke = sampleStroke([](double u) {
    return Vec3{3.3 * std::sin(2 * std::numbers::pi * 2 * u),
                3.4 * std::sin(2 * std::numbers::pi * 3 * u + 0.5), 4.3 - 1.6 * u};
  });
  return c;
}

Case boxCase(int nx) {
  Case c;
  c.name = "kuhn_box_45mm";
  const double h = 45.0 / nx;
  const int ny = static_cast<int>(std::round(10.0 / h));
  c.mesh = makeJitteredKuhnMesh(nx, ny, ny, h, {-22.5, -ny * h / 2, -ny * h / 2}, 0.2, 2006);
  c.lo = {-22.5, -ny * h / 2, -ny * h / 2};
  c.hi = {22.5, ny * h / 2, ny * h / 2};
  // dMax whose mean sub-tet edge is closest to 50 um (Kuhn tets: mean edge ~1.26 h).
  double best = 1e9;
  for (int d = 0; d <= 10; ++d) {
    const double e = 1.26 * h / std::pow(2.0, d);
    if (std::abs(std::log(e / 0.05)) < best) {
      best = std::abs(std::log(e / 0.05));
      c.dMax = d;
    }
  }
  const double top = c.hi[2];
  c.stroke = sampleStroke([top](double u) {
    return Vec3{-21.0 + 42.0 * u, 2.5 * std::sin(2 * std::numbers::pi * 3 * u),
                top - 0.6 - 0.8 * u};
  });
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  std::string which = "all";
  int stepMs = 2;
  int boxCells = 71;  // 71 x 16 x 16 cubes x 6 = 109k tets
  bool sweep = false;
  double strokeS = kDuration;
  std::vector<std::string> meshFiles;
  std::string boneDir = "bones";
  int fileDMax = -1;
  int threads = 0;  // 0: 1 (and 2 with --sweep)
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--mesh-file" && i + 1 < argc) {
      meshFiles.emplace_back(argv[++i]);
    } else if (a == "--bone-dir" && i + 1 < argc) {
      boneDir = argv[++i];
    } else if (a == "--dmax" && i + 1 < argc) {
      fileDMax = std::clamp(std::atoi(argv[++i]), 0, 12);
    } else if (a == "--mesh" && i + 1 < argc) {
      which = argv[++i];
    } else if (a == "--step-ms" && i + 1 < argc) {
      stepMs = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--threads" && i + 1 < argc) {
      threads = std::clamp(std::atoi(argv[++i]), 1, 64);
    } else if (a == "--sweep") {
      sweep = true;
    } else if (a == "--stroke-s" && i + 1 < argc) {
      strokeS = std::clamp(std::atof(argv[++i]), 0.001, kDuration);
    } else if (a == "--box-cells" && i + 1 < argc) {
      boxCells = std::max(4, std::atoi(argv[++i]));
    } else {
      std::fprintf(stderr,
                   "usage: bench_erosion [--mesh cube12|box|philips|femur|bones|all|none] "
                   "[--bone-dir DIR] [--step-ms N] [--threads N] [--box-cells NX] [--sweep] "
                   "[--stroke-s S] [--mesh-file MESH.vtu [--dmax D]]...\n");
      return 2;
    }
  }
  const bool known = which == "cube12" || which == "box" || which == "philips" ||
                     which == "femur" || which == "bones" || which == "all" || which == "none";
  if (!known) {
    std::fprintf(stderr, "bench_erosion: --mesh: unknown mesh '%s'\n", which.c_str());
    return 2;
  }
  // The bones of --mesh all|bones|philips|femur: philips.vtu and femur.vtu in --bone-dir (see the
  // README for the commands that make them).
  std::vector<std::string> files;
  if (which == "philips" || which == "bones" || which == "all")
    files.push_back(boneDir + "/philips.vtu");
  if (which == "femur" || which == "bones" || which == "all")
    files.push_back(boneDir + "/femur.vtu");
  files.insert(files.end(), meshFiles.begin(), meshFiles.end());
  meshFiles = files;
  const std::vector<int> threadCounts = threads > 0 ? std::vector<int>{threads}
                                        : sweep     ? std::vector<int>{1, 2}
                                                    : std::vector<int>{1};
#ifndef TETDRILL_BENCH_HAS_IO
  if (!meshFiles.empty()) {
    std::fprintf(stderr,
                 "bench_erosion: bones and --mesh-file need the io module (built without it)\n");
    return 2;
  }
#endif
  std::vector<Case> cases;
  if (which == "cube12" || which == "all") cases.push_back(cube12Case());
  if (which == "box" || which == "all") cases.push_back(boxCase(boxCells));
#ifdef TETDRILL_BENCH_HAS_IO
  for (const std::string& f : meshFiles) {
    try {
      cases.push_back(fileCase(f, fileDMax));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench_erosion: %s: %s\n", f.c_str(), e.what());
      return 2;
    }
  }
#endif
  if (sweep || strokeS < kDuration) {
    // Erosion only: the sweep's step lengths, or the one given; each with every thread count.
    std::vector<int> steps = sweep ? std::vector<int>{2, 5, 10, 20} : std::vector<int>{stepMs};
    std::printf(
        "{\"benchmark\": \"erosion_sweep\", \"note\": \"the erosion loop consumes the 1 kHz "
        "samples at its own rate: one capsule per step_ms samples, the chord swept since its "
        "previous step\", \"runs\": [\n");
    for (std::size_t ci = 0; ci < cases.size(); ++ci) {
      for (std::size_t si = 0; si < steps.size(); ++si) {
        for (std::size_t ti = 0; ti < threadCounts.size(); ++ti) {
          runErosionOnly(
              cases[ci], steps[si], strokeS, threadCounts[ti],
              ci + 1 == cases.size() && si + 1 == steps.size() && ti + 1 == threadCounts.size());
        }
      }
    }
    std::printf("]}\n");
    return 0;
  }
  std::printf("{\"benchmark\": \"erosion\", \"cases\": [\n");
  for (std::size_t ci = 0; ci < cases.size(); ++ci) {
    for (std::size_t ti = 0; ti < threadCounts.size(); ++ti) {
      runCase(cases[ci], stepMs, threadCounts[ti],
              ci + 1 == cases.size() && ti + 1 == threadCounts.size());
    }
  }
  std::printf("]}\n");
  return 0;
}
