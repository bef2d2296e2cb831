// SPDX-License-Identifier: AGPL-3.0-or-later
// A CT volume in Hounsfield units on a regular grid in the patient frame (LPS, mm), and the loader
// for DICOM series, NIfTI, NRRD and MetaImage. ITK is used inside; nothing of it shows here.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::io {

/// Geometry of a regular voxel grid, ITK's convention: the centre of voxel (i,j,k) is at
/// origin + direction * (spacing .* (i,j,k)). Patient frame LPS, millimetres.
struct ImageGrid {
  std::array<std::size_t, 3> size{0, 0, 0};  ///< voxels along i, j, k (i fastest in memory)
  std::array<double, 3> spacing{1, 1, 1};    ///< mm between voxel centres along i, j, k
  core::Vec3 origin{0, 0, 0};                ///< centre of voxel (0,0,0), mm (LPS)
  /// Row-major 3x3 matrix whose COLUMNS are the unit directions of the i, j, k axes (LPS).
  std::array<double, 9> direction{1, 0, 0, 0, 1, 0, 0, 0, 1};

  [[nodiscard]] std::size_t numVoxels() const { return size[0] * size[1] * size[2]; }
  [[nodiscard]] std::size_t index(std::size_t i, std::size_t j, std::size_t k) const {
    return i + size[0] * (j + size[1] * k);
  }
  /// Physical point (mm) of the continuous index (i, j, k).
  [[nodiscard]] core::Vec3 toPhysical(const core::Vec3& ijk) const;
  /// Continuous index of a physical point (inverse of toPhysical; direction may be any
  /// invertible matrix).
  [[nodiscard]] core::Vec3 toIndex(const core::Vec3& p) const;
  /// Volume of one voxel, mm^3.
  [[nodiscard]] double voxelVolume() const { return spacing[0] * spacing[1] * spacing[2]; }
  /// True when both grids have the same size, spacing, origin and direction (within 1e-6 mm).
  [[nodiscard]] bool sameGeometry(const ImageGrid& other) const;
};

/// A CT volume in HU. Never holds patient name or ID (they are not read).
struct CtVolume : ImageGrid {
  std::vector<float> hu;          ///< numVoxels() values, HU (after slope/intercept and offset)
  std::string modality;           ///< DICOM Modality (e.g. "CT"); empty for other formats
  std::string seriesDescription;  ///< DICOM Series Description; empty for other formats
  std::string seriesUid;          ///< DICOM Series Instance UID; empty for other formats
  std::string format;             ///< "DICOM", "NIfTI", "NRRD" or "MetaImage"
  std::vector<std::string>
      notes;  ///< what the loader chose or repaired (series, resampling), one line each
  /// What the loader had to leave out (skipped unreadable DICOM files and the gap they left),
  /// one line each; empty unless LoadOptions::skipUnreadable allowed it.
  std::vector<std::string> warnings;

  /// Trilinear HU at a continuous index; points outside the grid take the nearest edge voxel.
  [[nodiscard]] float sampleIndex(const core::Vec3& ijk) const;
  /// Smallest and largest HU.
  [[nodiscard]] std::array<float, 2> huRange() const;
};

/// Options of loadCt. Defaults: the series with the most slices, no offset.
struct LoadOptions {
  /// DICOM: Series Instance UID to load when the folder holds several series ("" = most slices).
  std::string seriesUid;
  /// Added to every voxel after Rescale Slope/Intercept: -1024 for data stored as HU+1024.
  double huOffset = 0.0;
  /// DICOM: slice gaps that differ from the median by more than this fraction (or a gantry tilt
  /// shifting slices in-plane by more than this fraction of a pixel) make the loader resample the
  /// stack onto a regular grid (spacing = median gap) instead of stacking it. Default 1 %.
  double gapTolerance = 0.01;
  /// DICOM: a file in the folder that is named like the series' slices (same name with the
  /// digits ignored, e.g. IM0007 among IM0001..IM0099) but is not a readable DICOM image (empty,
  /// another format, undecodable pixels) is an error by default, since a slice of the patient
  /// would be missing. When true, such files are skipped, each named in CtVolume::warnings
  /// together with the gap left in the stack.
  bool skipUnreadable = false;
  /// NIfTI/NRRD/MetaImage: a header announcing more voxels than this is refused before anything
  /// is allocated (default 2^30, 4 GiB of float HU; a large clinical CT has about 2^28).
  std::uint64_t maxVoxels = std::uint64_t{1} << 30;
};

/// Loads a CT: a folder of DICOM files (one series, see LoadOptions), or a .nii/.nii.gz, .nrrd/
/// .nhdr, .mha/.mhd file. DICOM slices are ordered by position along the slice normal; uneven
/// gaps and gantry tilt are resampled onto a regular grid with a note naming the largest gap.
/// Throws InputError (one line, naming the file) for anything unusable: empty folder, single
/// slice, mixed orientations or sizes, undecodable pixel data, truncated or corrupt files.
CtVolume loadCt(const std::filesystem::path& input, const LoadOptions& options = {});

}  // namespace tetdrill::io
