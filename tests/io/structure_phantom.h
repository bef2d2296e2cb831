// SPDX-License-Identifier: AGPL-3.0-or-later
// A temporal-bone phantom for the structures-at-risk tests: a mastoid-like block of bone with a
// facial-nerve-like canal and a sigmoid-sinus-like channel as labels at known positions, and
// writers for label maps (3D Slicer .seg.nrrd written by hand, NIfTI through ITK).
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/label_map.h"

namespace tetdrill::test {

/// Geometry, mm (LPS), grid 0.5 mm, 60 x 50 x 50 voxels from the origin (0,0,0):
///   bone block x 3..27, y 3..22, z 3..22 minus the two channels (soft tissue, 0 HU... -1000);
///   facial nerve (label 1): cylinder along z, axis (x, y) = (15, 8), radius 1.0;
///   sigmoid sinus (label 2): cylinder along x, axis (y, z) = (17, 12), radius 2.5.
/// Surfaces 9 - 1 - 2.5 = 5.5 mm apart where the axes cross (x = 15, z = 12).
struct TemporalBonePhantom {
  io::CtVolume ct;
  io::LabelVolume labels;  ///< one layer on the CT grid; segments named
  static constexpr double kNerveX = 15, kNerveY = 8, kNerveR = 1.0;
  static constexpr double kSinusY = 17, kSinusZ = 12, kSinusR = 2.5;
};
TemporalBonePhantom makeTemporalBonePhantom();

/// Writes a single-layer label map as a 3D Slicer segmentation (.seg.nrrd, raw uint8) with
/// Segment<N>_* keys from `labels.segments`; `extraHeader` lines are appended to the header
/// (to corrupt it on purpose).
void writeSegNrrd(const io::LabelVolume& labels, const std::filesystem::path& file,
                  const std::vector<std::string>& extraHeader = {}, bool withSegments = true);

/// Writes layer 0 as an int16 NIfTI (or any ITK format by extension) with its full geometry.
void writeLabelImage(const io::LabelVolume& labels, const std::filesystem::path& file);

/// Brute force: the smallest distance (mm) from p to a voxel centre of `label` (layer 0).
double bruteDistanceToVoxels(const io::LabelVolume& labels, std::int32_t label,
                             const core::Vec3& p);

}  // namespace tetdrill::test
