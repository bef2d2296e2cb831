// SPDX-License-Identifier: AGPL-3.0-or-later
// The meshing pipeline: surface -> check -> TetGen -> keep bone regions -> density, with retries.
#include "tetdrill/io/bone_mesher.h"

#include <chrono>
#include <cmath>
#include <map>

#include "tet_subset.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/cancel.h"

namespace tetdrill::io {
namespace {

using Clock = std::chrono::steady_clock;

class StageClock {
 public:
  StageClock(MeshingStats& stats, const ProgressCallback& progress)
      : stats_(stats), progress_(progress) {}
  void begin(const char* stage, double fraction) {
    stage_ = stage;
    start_ = Clock::now();
    if (progress_) progress_(stage, fraction);
  }
  void end() {
    const double s = std::chrono::duration<double>(Clock::now() - start_).count();
    for (auto& st : stats_.stages) {
      if (st.stage == stage_) {
        st.seconds += s;
        return;
      }
    }
    stats_.stages.push_back({stage_, s});
  }

 private:
  MeshingStats& stats_;
  const ProgressCallback& progress_;
  std::string stage_;
  Clock::time_point start_;
};

// Keeps TetGen regions (material ids) whose tets lie mostly in bone voxels: inner shells of the
// surface bound cavities that TetGen fills as separate regions.
void keepBoneRegions(core::TetMesh& mesh, const LabelMap& labels, MeshingStats& stats) {
  if (mesh.material.size() != mesh.numTets()) return;
  std::map<std::int32_t, std::pair<double, double>> regions;  // id -> (bone volume, volume)
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    const auto& tet = mesh.tets[t];
    const auto a = mesh.point(tet[0]), b = mesh.point(tet[1]), c = mesh.point(tet[2]),
               d = mesh.point(tet[3]);
    const double v = std::abs(core::signedVolume(a, b, c, d));
    core::Vec3 centroid{};
    for (int k = 0; k < 3; ++k) centroid[k] = 0.25 * (a[k] + b[k] + c[k] + d[k]);
    const core::Vec3 q = labels.toIndex(centroid);
    bool bone = true;
    std::array<std::size_t, 3> ijk{};
    for (int k = 0; k < 3; ++k) {
      const double r = std::round(q[k]);
      if (r < 0 || r >= static_cast<double>(labels.size[k])) bone = false;
      ijk[k] = bone ? static_cast<std::size_t>(r) : 0;
    }
    bone = bone && labels.labels[labels.index(ijk[0], ijk[1], ijk[2])] != 0;
    auto& r = regions[mesh.material[t]];
    r.first += bone ? v : 0.0;
    r.second += v;
  }
  if (regions.size() <= 1) {
    mesh.material.assign(mesh.numTets(), 0);
    return;
  }
  std::map<std::int32_t, bool> boneRegion;
  for (const auto& [id, r] : regions) boneRegion[id] = r.first > 0.5 * r.second;
  std::vector<std::uint8_t> keep(mesh.numTets());
  std::size_t dropped = 0;
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    keep[t] = boneRegion[mesh.material[t]] ? 1 : 0;
    dropped += 1 - keep[t];
  }
  core::TetMesh kept = keptTets(mesh, keep);
  if (kept.tets.empty() || dropped == 0) return;  // none classified as bone: keep all
  stats.notes.push_back("removed " + std::to_string(dropped) +
                        " tets filling cavities enclosed by the bone surface");
  kept.material.assign(kept.numTets(), 0);
  mesh = std::move(kept);
}

}  // namespace

MeshingResult meshBone(const CtVolume& ct, const LabelMap& labels, const MeshingParams& params,
                       const ProgressCallback& progress, const std::atomic<bool>* cancel) {
  if (labels.labels.size() != labels.numVoxels() || labels.numVoxels() == 0) {
    throw InputError("meshing: the label map is empty");
  }
  if (params.maxAttempts < 1) throw InputError("meshing: maxAttempts must be at least 1");
  MeshingResult result;
  MeshingStats& stats = result.stats;
  stats.boneVoxels = 0;
  for (auto l : labels.labels) stats.boneVoxels += l != 0 ? 1 : 0;
  if (stats.boneVoxels == 0) throw InputError("meshing: the label map selects no bone voxel");
  StageClock clock(stats, progress);

  bool meshed = false;
  std::string failures;
  for (int attempt = 0; attempt < params.maxAttempts && !meshed; ++attempt) {
    throwIfCancelled(cancel, "meshing");
    stats.attempts = attempt + 1;
    // Retry ladder (documented at MeshingParams): no windowed-sinc, then coarser surfaces.
    MeshingParams p = params;
    if (attempt >= 1) p.smoothingIterations = 0;
    if (attempt >= 2) p.oversampling = 1.0;
    if (attempt >= 3) p.targetTriangles = std::max(100, params.targetTriangles >> (attempt - 2));
    clock.begin("surface", 0.05 + 0.02 * attempt);
    double h = 0.0;
    core::SurfaceMesh surface = extractBoneSurface(labels, p, &h);
    clock.end();
    throwIfCancelled(cancel, "meshing");
    clock.begin("check", 0.3);
    const std::string problem = checkClosedManifold(surface);
    clock.end();
    std::string what = "attempt " + std::to_string(attempt + 1) + " (" +
                       std::to_string(surface.triangles.size()) + " triangles)";
    if (!problem.empty()) {
      failures += (failures.empty() ? "" : "; ") + what + ": " + problem;
      stats.notes.push_back(what + ": surface check failed: " + problem +
                            "; retrying (see MeshingParams)");
      continue;
    }
    throwIfCancelled(cancel, "meshing");
    clock.begin("tetgen", 0.35);
    try {
      result.mesh = tetrahedralizeSurface(surface, p.tetgen, "bone surface", cancel);
      meshed = true;
      stats.surfaceTriangles = surface.triangles.size();
    } catch (const Cancelled&) {
      throw;
    } catch (const Error& e) {
      failures += (failures.empty() ? "" : "; ") + what + ": " + e.what();
      stats.notes.push_back(what + ": " + e.what() + "; retrying (see MeshingParams)");
    }
    clock.end();
  }
  if (!meshed) {
    throw ProcessingError("meshing failed after " + std::to_string(stats.attempts) +
                          " attempts: " + failures);
  }
  throwIfCancelled(cancel, "meshing");
  keepBoneRegions(result.mesh, labels, stats);
  clock.begin("density", 0.85);
  assignDensity(result.mesh, ct);
  clock.end();
  result.surface = boundarySurface(result.mesh);
  stats.tets = result.mesh.numTets();
  stats.points = result.mesh.numPoints();
  stats.minDihedralDeg = minDihedralAngleDeg(result.mesh);
  stats.volumeMm3 = core::totalVolume(result.mesh);
  if (progress) progress("done", 1.0);
  return result;
}

}  // namespace tetdrill::io
