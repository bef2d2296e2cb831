// SPDX-License-Identifier: AGPL-3.0-or-later
// Structures at risk from a label map: signed distance fields (ITK's Maurer distance map, mm)
// for core::StructureMonitor, closed smoothed surfaces for display (VTP with names and colours),
// and the one call the commands use to go from files to structures.
#pragma once
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/label_map.h"

namespace tetdrill::io {

/// Parameters of structureDistanceField.
struct DistanceFieldParams {
  /// The field covers the structure's bounding box grown by this much on every side (mm, default
  /// 12). Beyond it the field is an upper bound (see core::DistanceField), so warnings are exact
  /// for every distance below the padding.
  double paddingMm = 12.0;
};

/// Signed distance (mm, negative inside) to the voxels of `segment` (label in its layer): the
/// distance from a voxel centre outside to the nearest centre of a structure voxel, computed by
/// ITK's SignedMaurerDistanceMapImageFilter on the padded box, in the label map's frame (LPS).
/// Throws InputError when the structure has no voxel.
std::shared_ptr<const core::DistanceField> structureDistanceField(
    const LabelVolume& labels, const SegmentInfo& segment, const DistanceFieldParams& params = {});

/// What the commands give to describe structures.
struct StructureInputs {
  std::filesystem::path labelMap;            ///< --structures
  std::filesystem::path labelTable;          ///< --label-table (may be empty)
  std::vector<StructureChoice> choices;      ///< --structure (may be empty: every label present)
  std::vector<std::int32_t> boneLabels;      ///< --bone-labels (not structures at risk)
  double marginMm = core::kDefaultMarginMm;  ///< --margin
};

/// Loads the label map and table, chooses the structures and builds one distance field for
/// every non-bone structure (in the label map's own frame). Throws InputError as the functions
/// it calls do, and when every chosen structure is a bone label.
std::vector<core::Structure> loadStructures(const StructureInputs& inputs,
                                            std::vector<std::string>* notes = nullptr);

/// A structure's closed, smoothed surface (LPS mm): its voxels as a binary map through
/// extractBoneSurface (Gaussian-blurred level set, windowed-sinc smoothing).
core::SurfaceMesh structureSurface(const LabelVolume& labels, const SegmentInfo& segment,
                                   const MeshingParams& params);

/// Surfaces of several structures with their names and colours.
struct NamedSurface {
  SegmentInfo segment;
  core::SurfaceMesh surface;
};

/// Writes the surfaces into one .vtp, atomically: cell data `label` (int32) and `rgb` (uchar x3),
/// field data `structure_names`, `structure_labels`, `structure_rgb`, `frame` = "LPS", `units` =
/// "mm".
void writeStructureSurfaces(const std::vector<NamedSurface>& surfaces,
                            const std::filesystem::path& file);

/// Structures of a label map resampled into a CT's frame (for `tetdrill mesh --structures`).
struct CtStructures {
  LabelVolume onCt;                  ///< the label map on the CT's grid
  std::vector<StructureSpec> specs;  ///< chosen structures; bone ones join the drillable bone
};

/// Loads, resamples into `ct`'s frame and chooses (see chooseStructures, resampleLabels).
CtStructures prepareCtStructures(const StructureInputs& inputs, const ImageGrid& ct);

/// Adds the voxels of the bone labels to a bone mask (on any grid: nearest CT voxel of each mask
/// voxel centre). Returns the number of voxels added.
std::size_t joinBoneLabels(const CtStructures& structures, LabelMap& bone);

/// Per-tet label side array: the bone label at the tet's centroid (nearest voxel), else at its
/// vertices, else 0 (bone from the HU threshold alone). Written into mesh.material.
void labelTets(const CtStructures& structures, core::TetMesh& mesh);

/// Closed smoothed surfaces of every non-bone structure (targetTriangles each).
std::vector<NamedSurface> protectedSurfaces(const CtStructures& structures,
                                            const MeshingParams& params);

}  // namespace tetdrill::io
