// SPDX-License-Identifier: AGPL-3.0-or-later
#include "mesh_carve.h"

#include <sstream>

#include "cli_support.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/render/session.h"

namespace tetdrill::cli {

io::CarveDetail parseCarveDetail(const std::string& text) {
  if (text == "fine") return io::CarveDetail::kFine;
  if (text == "normal") return io::CarveDetail::kNormal;
  if (text == "coarse") return io::CarveDetail::kCoarse;
  throw InputError("--detail: expected fine, normal or coarse, got '" + text + "'");
}

void writeCarvedBone(const io::CtVolume& ct, const io::LabelMap& labels, double thresholdHu,
                     io::CarveDetail detail, const std::filesystem::path& out,
                     const std::filesystem::path& statsFile, const std::string& source,
                     nlohmann::json stats, const std::function<void(const std::string&)>& report) {
  io::CarveBoneParams params;
  params.detail = detail;
  report("carving: root mesh of the dilated bone, then the CT into its sub-tets");
  const io::CarvedBone bone = io::carveBone(ct, labels, thresholdHu, params);
  for (const auto& n : bone.roots.stats.notes) report("note: " + cliWording(n));
  const core::TetMesh& roots = bone.hierarchy.rootMesh();
  const core::HierarchyStats hs = bone.hierarchy.stats();
  StagedOutputs staged;
  render::SessionSettings settings;
  settings.source = source;
  render::saveSession(staged.stage(out), bone.hierarchy, settings);
  if (!statsFile.empty()) {
    stats["carve"] = {{"root_tets", roots.numTets()},
                      {"root_min_dihedral_deg", io::minDihedralAngleDeg(roots)},
                      {"root_max_radius_edge", io::maxRadiusEdgeRatio(roots)},
                      {"root_dihedral_histogram_5deg", io::dihedralHistogram(roots)},
                      {"margin_mm", bone.marginMm},
                      {"leaf_edge_mm", bone.leafEdgeMm},
                      {"depth_max", bone.carve.deepest},
                      {"nodes", hs.nodes},
                      {"live_leaves", hs.liveLeaves},
                      {"visible_faces", hs.visibleFaces},
                      {"volume_mm3", bone.hierarchy.remainingVolumeMm3()},
                      {"carve_seconds", bone.carveSeconds},
                      {"rule", "nearest_voxel"},
                      {"notes", bone.roots.stats.notes}};
    stats["bone_voxels"] = labels.boneVoxels;
    staged.writeText(statsFile, stats.dump(2) + "\n");
  }
  staged.commit();
  std::ostringstream done;
  done << "done: carved bone, " << roots.numTets() << " root tets, " << hs.liveLeaves
       << " sub-tets, " << bone.hierarchy.remainingVolumeMm3() << " mm3";
  report(done.str());
}

}  // namespace tetdrill::cli
