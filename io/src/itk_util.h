// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal: ITK exceptions to one-line messages, the ITK file loader, and CtVolume/ImageGrid <->
// itk::Image copies.
#pragma once
#include <itkImage.h>

#include <cstdint>
#include <filesystem>
#include <string>

#include "tetdrill/io/ct_volume.h"

namespace tetdrill::io::detail {

/// The description of an ITK exception on one line, without ITK's file/line prefix.
std::string itkMessage(const std::exception& e);

/// Reads a NIfTI (.nii/.nii.gz), NRRD (.nrrd/.nhdr) or MetaImage (.mha/.mhd) file, `ext` being
/// the lower-case extension; headers and data sizes are checked first (itk_image_file.cpp).
CtVolume loadItkFile(const std::filesystem::path& file, const std::string& ext,
                     std::uint64_t maxVoxels);

/// Copies the geometry of an ITK image into a grid.
template <typename ImageT>
void gridFromItk(const ImageT* image, ImageGrid& grid) {
  const auto region = image->GetLargestPossibleRegion();
  for (unsigned a = 0; a < 3; ++a) {
    grid.size[a] = region.GetSize()[a];
    grid.spacing[a] = image->GetSpacing()[a];
    grid.origin[a] = image->GetOrigin()[a];
    for (unsigned b = 0; b < 3; ++b) grid.direction[3 * a + b] = image->GetDirection()(a, b);
  }
}

/// Copies a grid's geometry onto an ITK image and allocates it.
template <typename ImageT>
void allocateLike(const ImageGrid& grid, ImageT* image) {
  typename ImageT::RegionType region;
  typename ImageT::SpacingType spacing;
  typename ImageT::PointType origin;
  typename ImageT::DirectionType direction;
  for (unsigned a = 0; a < 3; ++a) {
    region.SetSize(a, grid.size[a]);
    region.SetIndex(a, 0);
    spacing[a] = grid.spacing[a];
    origin[a] = grid.origin[a];
    for (unsigned b = 0; b < 3; ++b) direction(a, b) = grid.direction[3 * a + b];
  }
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
}

}  // namespace tetdrill::io::detail
