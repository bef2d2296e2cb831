// SPDX-License-Identifier: AGPL-3.0-or-later
// Synthetic CT phantoms with known geometry, written by the tests themselves (NIfTI and DICOM via
// ITK), and small helpers shared by the io tests.
#pragma once
#include <array>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/ct_volume.h"

namespace tetdrill::test {

/// Empty folder under TETDRILL_TEST_OUTPUT (removed first if it exists).
std::filesystem::path freshDir(const std::string& name);

/// Inside test: true where the phantom has bone (physical point, mm).
using Inside = std::function<bool(const core::Vec3&)>;

/// A CT of `grid` geometry: HU = -1000 + 2000 * (fraction of 4^3 sub-samples inside), i.e. the
/// 0 HU level is the object boundary (partial volume like a real scanner).
io::CtVolume makePhantom(const io::ImageGrid& grid, const Inside& inside);

/// Spherical shell (outer radius r1, cavity radius r0) centred at c.
Inside shell(const core::Vec3& c, double r0, double r1);

/// Writes a CT as NIfTI (float) with its full geometry.
void writeNifti(const io::CtVolume& volume, const std::filesystem::path& file);

/// Writes a CT as a DICOM series of single-frame CT slices (int16 stored values
/// (HU - intercept) / slope). `slicePositions` (mm along the slice normal, relative to origin)
/// overrides the even k * spacing[2] positions; the HU of each slice is then evaluated at that
/// position by `inside`. `seriesUid` groups the slices.
void writeDicomSeries(const io::CtVolume& volume, const std::filesystem::path& folder, double slope,
                      double intercept, const std::string& seriesUid,
                      const std::vector<double>& slicePositions = {},
                      const Inside& inside = nullptr);

/// Volume-weighted centroid and second moments (covariance) of a tet mesh.
struct Moments {
  double volume = 0.0;
  core::Vec3 centroid{};
  std::array<double, 9> covariance{};
};
Moments moments(const core::TetMesh& mesh);

}  // namespace tetdrill::test
