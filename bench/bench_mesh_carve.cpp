// SPDX-License-Identifier: AGPL-3.0-or-later
#include "bench_mesh_carve.h"

#include <chrono>
#include <fstream>

#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/mesh_fidelity.h"

namespace tetdrill::bench {

namespace {

nlohmann::json toJson(const io::DistanceStats& d) {
  return {{"mean_mm", d.mean},    {"p95_mm", d.p95},
          {"max_mm", d.max},      {"beyond_1_voxel", d.fractionBeyondVoxel},
          {"samples", d.samples}, {"max_at_mm", d.maxAt}};
}

// The remaining sub-tets as a TetMesh (for the shape measures of io).
core::TetMesh leavesAsMesh(const core::SubTetMesh& s) {
  core::TetMesh m;
  m.points = s.points;
  m.tets = s.tets;
  return m;
}

}  // namespace

bool parseDetail(const std::string& s, io::CarveDetail& out) {
  if (s == "fine")
    out = io::CarveDetail::kFine;
  else if (s == "normal")
    out = io::CarveDetail::kNormal;
  else if (s == "coarse")
    out = io::CarveDetail::kCoarse;
  else
    return false;
  return true;
}

bool parseRule(const std::string& s, core::CarveRule& out) {
  if (s == "trilinear")
    out = core::CarveRule::kTrilinear;
  else if (s == "nearest")
    out = core::CarveRule::kNearestVoxel;
  else
    return false;
  return true;
}

void benchCarve(const io::CtVolume& ct, const io::LabelMap& labels, double thresholdHu,
                const io::CarveBoneParams& params, bool fidelity,
                const std::filesystem::path& saveSession, nlohmann::json& j) {
  const auto t0 = std::chrono::steady_clock::now();
  const io::CarvedBone bone = io::carveBone(ct, labels, thresholdHu, params);
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (const auto& st : bone.roots.stats.stages) j["seconds"]["roots_" + st.stage] = st.seconds;
  j["seconds"]["carve"] = bone.carveSeconds;
  j["seconds"]["roots_and_carve"] = total;
  const core::TetMesh& roots = bone.hierarchy.rootMesh();
  j["rule"] = params.rule == core::CarveRule::kTrilinear ? "trilinear" : "nearest";
  j["margin_mm"] = bone.marginMm;
  j["leaf_edge_target_mm"] = bone.leafEdgeMm;
  j["carve_depth_max"] = bone.carve.deepest;
  j["roots"] = {{"tets", roots.numTets()},
                {"surface_triangles", bone.roots.stats.surfaceTriangles},
                {"volume_mm3", core::totalVolume(roots)},
                {"min_dihedral_deg", io::minDihedralAngleDeg(roots)},
                {"max_radius_edge", io::maxRadiusEdgeRatio(roots)},
                {"dihedral_histogram_5deg", io::dihedralHistogram(roots)},
                {"notes", bone.roots.stats.notes}};
  const core::HierarchyStats hs = bone.hierarchy.stats();
  j["hierarchy"] = {{"nodes", hs.nodes},
                    {"leaves", hs.leaves},
                    {"live_leaves", hs.liveLeaves},
                    {"visible_faces", hs.visibleFaces},
                    {"bytes", hs.bytes},
                    {"erased_nodes", bone.carve.erasedNodes},
                    {"refined_nodes", bone.carve.refinedNodes},
                    {"leaves_decided_by_rule", bone.carve.leavesDecided}};
  const core::TetMesh leaves = leavesAsMesh(bone.hierarchy.remainingSubTets());
  j["leaves"] = {{"min_dihedral_deg", io::minDihedralAngleDeg(leaves)},
                 {"max_radius_edge", io::maxRadiusEdgeRatio(leaves)}};
  if (!saveSession.empty()) {
    core::writeAtomically(saveSession, [&](const std::filesystem::path& tmp) {
      std::ofstream out(tmp, std::ios::binary);
      bone.hierarchy.save(out);
      if (!out.flush()) throw InputError(tmp.string() + ": cannot write");
    });
  }
  if (fidelity) {
    const auto tf = std::chrono::steady_clock::now();
    const core::SurfaceMesh surface = bone.hierarchy.visibleSurface();
    const auto f =
        io::measureFidelity(ct, thresholdHu, surface, bone.hierarchy.remainingVolumeMm3(),
                            double(labels.boneVoxels) * labels.voxelVolume());
    j["visible_triangles"] = surface.triangles.size();
    j["fidelity"] = {{"volume_ratio", f.volumeRatio},
                     {"mean_spacing_mm", f.meanSpacingMm},
                     {"iso_triangles", f.isoTriangles},
                     {"iso_to_mesh", toJson(f.isoToMesh)},
                     {"mesh_to_iso", toJson(f.meshToIso)}};
    j["seconds"]["fidelity"] =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - tf).count();
  }
}

}  // namespace tetdrill::bench
