// SPDX-License-Identifier: AGPL-3.0-or-later
// Bone segmentation of a CT by Hounsfield thresholds, with ROI, optional isotropic resampling and
// clean-up (connected components, closing, cavity filling).
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "tetdrill/io/ct_volume.h"

namespace tetdrill::io {

/// An axis-aligned box. In mm (patient frame, LPS) or in voxel indices (inclusive), see
/// SegmentationParams.
struct Box {
  core::Vec3 lo{0, 0, 0};
  core::Vec3 hi{0, 0, 0};
};

/// Parameters of segmentBone. Defaults keep cortical and dense trabecular bone of a CT.
struct SegmentationParams {
  double lowerHu = 300.0;   ///< voxels with lowerHu <= HU <= upperHu are bone (default 300)
  double upperHu = 3000.0;  ///< (default 3000: above that is metal)
  /// Region of interest in mm in the patient frame (LPS); the voxels whose centres fall inside
  /// the box are kept. Unset: whole volume.
  std::optional<Box> roiMm;
  /// Region of interest in voxel indices of the input, inclusive. Unset: whole volume.
  std::optional<Box> roiVoxels;
  /// > 0: resample the (cropped) CT trilinearly to this isotropic spacing (mm) first. 0: keep.
  double isotropicSpacing = 0.0;
  /// Connected components (6-connected) kept: 0 = only the largest (default); > 0 = every
  /// component of at least this volume (mm^3).
  double minComponentVolumeMm3 = 0.0;
  /// > 0: morphological closing with a ball of this radius (mm) before the components. 0: off.
  double closingRadiusMm = 0.0;
  /// Fill background regions not connected to the outside of the box (off by default: mastoid
  /// air cells and the medullary canal are real cavities).
  bool fillCavities = false;
};

/// Binary label map on its own grid (the cropped/resampled grid), 1 = bone, 0 = background.
/// `hu` holds the CT on the same grid (what the mask was thresholded from).
struct LabelMap : ImageGrid {
  std::vector<std::uint8_t> labels;
  std::vector<float> hu;
  std::size_t boneVoxels = 0;
  std::size_t components = 0;  ///< components kept
};

/// Segments bone. Throws InputError when the ROI is empty/outside the volume or when nothing is
/// selected (message names the threshold). Reentrant; `cancel` (may be null) is polled between
/// steps and raises io::Cancelled (cancel.h).
LabelMap segmentBone(const CtVolume& volume, const SegmentationParams& params = {},
                     const std::atomic<bool>* cancel = nullptr);

/// Writes the label map (uint8, same physical frame as the CT) as .nrrd/.nhdr or .nii/.nii.gz,
/// atomically, so that 3D Slicer shows it on top of the CT.
void writeLabelMap(const LabelMap& labels, const std::filesystem::path& file);

}  // namespace tetdrill::io
