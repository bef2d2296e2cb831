// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/io/segmentation.h"

#include <itkImageFileWriter.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include <algorithm>
#include <cmath>
#include <deque>
#include <sstream>

#include "itk_util.h"
#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/cancel.h"

namespace tetdrill::io {
namespace {

namespace fs = std::filesystem;

void checkCancel(const std::atomic<bool>* cancel) { throwIfCancelled(cancel, "segmentation"); }

std::string boxText(const Box& b) {
  std::ostringstream s;
  s << b.lo[0] << "," << b.lo[1] << "," << b.lo[2] << "," << b.hi[0] << "," << b.hi[1] << ","
    << b.hi[2];
  return s.str();
}

// 6-connected components of `mask` (value 1). Returns the component id per voxel (-1 outside)
// and the voxel count of each component.
std::vector<std::size_t> components6(const ImageGrid& g, const std::vector<std::uint8_t>& mask,
                                     std::uint8_t value, std::vector<std::int32_t>& id) {
  const std::size_t nx = g.size[0], ny = g.size[1], nz = g.size[2];
  id.assign(mask.size(), -1);
  std::vector<std::size_t> counts;
  std::vector<std::size_t> stack;
  for (std::size_t seed = 0; seed < mask.size(); ++seed) {
    if (mask[seed] != value || id[seed] >= 0) continue;
    const auto label = static_cast<std::int32_t>(counts.size());
    std::size_t count = 0;
    stack.push_back(seed);
    id[seed] = label;
    while (!stack.empty()) {
      const std::size_t v = stack.back();
      stack.pop_back();
      ++count;
      const std::size_t i = v % nx, j = (v / nx) % ny, k = v / (nx * ny);
      const auto visit = [&](std::size_t w) {
        if (mask[w] == value && id[w] < 0) {
          id[w] = label;
          stack.push_back(w);
        }
      };
      if (i > 0) visit(v - 1);
      if (i + 1 < nx) visit(v + 1);
      if (j > 0) visit(v - nx);
      if (j + 1 < ny) visit(v + nx);
      if (k > 0) visit(v - nx * ny);
      if (k + 1 < nz) visit(v + nx * ny);
    }
    counts.push_back(count);
  }
  return counts;
}

// Binary dilation (grow = true) or erosion with a ball given as voxel offsets. Out-of-grid voxels
// count as background for dilation and as foreground for erosion (the box edge does not erode).
std::vector<std::uint8_t> morph(const ImageGrid& g, const std::vector<std::uint8_t>& in,
                                const std::vector<std::array<int, 3>>& ball, bool grow) {
  const int nx = static_cast<int>(g.size[0]), ny = static_cast<int>(g.size[1]),
            nz = static_cast<int>(g.size[2]);
  std::vector<std::uint8_t> out(in);
  const std::uint8_t target = grow ? 0 : 1;  // voxels that may change
  for (int k = 0; k < nz; ++k) {
    for (int j = 0; j < ny; ++j) {
      for (int i = 0; i < nx; ++i) {
        const std::size_t v = g.index(i, j, k);
        if (in[v] != target) continue;
        for (const auto& o : ball) {
          const int a = i + o[0], b = j + o[1], c = k + o[2];
          const bool inside = a >= 0 && b >= 0 && c >= 0 && a < nx && b < ny && c < nz;
          const std::uint8_t w = inside ? in[g.index(a, b, c)] : (grow ? 0 : 1);
          if (w != target) {
            out[v] = grow ? 1 : 0;
            break;
          }
        }
      }
    }
  }
  return out;
}

}  // namespace

LabelMap segmentBone(const CtVolume& volume, const SegmentationParams& params,
                     const std::atomic<bool>* cancel) {
  if (volume.numVoxels() == 0 || volume.hu.size() != volume.numVoxels()) {
    throw InputError("segmentation: empty CT volume");
  }
  if (!(params.lowerHu <= params.upperHu)) {
    throw InputError("threshold: lower bound " + std::to_string(params.lowerHu) +
                     " is above the upper bound " + std::to_string(params.upperHu));
  }
  for (const auto* box :
       {params.roiMm ? &*params.roiMm : nullptr, params.roiVoxels ? &*params.roiVoxels : nullptr}) {
    if (box == nullptr) continue;
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(box->lo[a]) || !std::isfinite(box->hi[a])) {
        throw InputError("roi: the box has a coordinate that is not a finite number");
      }
    }
  }
  if (!std::isfinite(params.isotropicSpacing) || !std::isfinite(params.lowerHu) ||
      !std::isfinite(params.upperHu)) {
    throw InputError("segmentation: threshold and spacing must be finite numbers");
  }
  // 1. Crop: index range [i0, i1] (inclusive) per axis. Indices are clamped before the integer
  // conversion so that absurd boxes (1e30 mm) stay defined behaviour.
  const auto toIndex = [](double x) { return static_cast<long long>(std::clamp(x, -1e12, 1e12)); };
  std::array<long long, 3> i0{0, 0, 0}, i1{};
  for (int a = 0; a < 3; ++a) i1[a] = static_cast<long long>(volume.size[a]) - 1;
  if (params.roiVoxels) {
    for (int a = 0; a < 3; ++a) {
      const auto lo =
          toIndex(std::ceil(std::min(params.roiVoxels->lo[a], params.roiVoxels->hi[a]) - 1e-9));
      const auto hi =
          toIndex(std::floor(std::max(params.roiVoxels->lo[a], params.roiVoxels->hi[a]) + 1e-9));
      i0[a] = std::max(i0[a], lo);
      i1[a] = std::min(i1[a], hi);
    }
  }
  if (params.roiMm) {
    std::array<double, 3> lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (int c = 0; c < 8; ++c) {
      const core::Vec3 p{(c & 1) ? params.roiMm->hi[0] : params.roiMm->lo[0],
                         (c & 2) ? params.roiMm->hi[1] : params.roiMm->lo[1],
                         (c & 4) ? params.roiMm->hi[2] : params.roiMm->lo[2]};
      const core::Vec3 q = volume.toIndex(p);
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], q[a]);
        hi[a] = std::max(hi[a], q[a]);
      }
    }
    for (int a = 0; a < 3; ++a) {
      i0[a] = std::max(i0[a], toIndex(std::ceil(lo[a] - 1e-6)));
      i1[a] = std::min(i1[a], toIndex(std::floor(hi[a] + 1e-6)));
    }
  }
  for (int a = 0; a < 3; ++a) {
    if (i1[a] < i0[a]) {
      throw InputError(std::string(params.roiMm ? "roi " + boxText(*params.roiMm)
                                                : "roiVoxels " + boxText(*params.roiVoxels)) +
                       ": the box does not overlap the CT volume");
    }
  }
  LabelMap out;
  out.direction = volume.direction;
  out.spacing = volume.spacing;
  out.origin = volume.toPhysical({double(i0[0]), double(i0[1]), double(i0[2])});
  for (int a = 0; a < 3; ++a) out.size[a] = static_cast<std::size_t>(i1[a] - i0[a] + 1);

  // 2. HU on the output grid: cropped copy, or trilinear resampling to the isotropic spacing.
  std::array<double, 3> step{1, 1, 1};
  if (params.isotropicSpacing > 0) {
    for (int a = 0; a < 3; ++a) {
      step[a] = params.isotropicSpacing / volume.spacing[a];
      out.spacing[a] = params.isotropicSpacing;
      out.size[a] =
          static_cast<std::size_t>(std::floor(double(i1[a] - i0[a]) / step[a] + 1e-9)) + 1;
    }
  } else if (params.isotropicSpacing < 0) {
    throw InputError("isotropicSpacing: must be positive");
  }
  out.hu.resize(out.numVoxels());
  for (std::size_t k = 0; k < out.size[2]; ++k) {
    checkCancel(cancel);
    for (std::size_t j = 0; j < out.size[1]; ++j) {
      for (std::size_t i = 0; i < out.size[0]; ++i) {
        float v;
        if (params.isotropicSpacing > 0) {
          v = volume.sampleIndex({double(i0[0]) + double(i) * step[0],
                                  double(i0[1]) + double(j) * step[1],
                                  double(i0[2]) + double(k) * step[2]});
        } else {
          v = volume.hu[volume.index(static_cast<std::size_t>(i0[0]) + i,
                                     static_cast<std::size_t>(i0[1]) + j,
                                     static_cast<std::size_t>(i0[2]) + k)];
        }
        out.hu[out.index(i, j, k)] = v;
      }
    }
  }

  // 3. Threshold (and, for an mm ROI on an oblique grid, keep only centres inside the box).
  out.labels.assign(out.numVoxels(), 0);
  std::size_t selected = 0;
  for (std::size_t k = 0; k < out.size[2]; ++k) {
    for (std::size_t j = 0; j < out.size[1]; ++j) {
      for (std::size_t i = 0; i < out.size[0]; ++i) {
        const std::size_t v = out.index(i, j, k);
        const float h = out.hu[v];
        bool bone = h >= params.lowerHu && h <= params.upperHu;
        if (bone && params.roiMm) {
          const core::Vec3 p = out.toPhysical({double(i), double(j), double(k)});
          for (int a = 0; a < 3; ++a) {
            const double lo = std::min(params.roiMm->lo[a], params.roiMm->hi[a]);
            const double hi = std::max(params.roiMm->lo[a], params.roiMm->hi[a]);
            if (p[a] < lo - 1e-6 || p[a] > hi + 1e-6) bone = false;
          }
        }
        out.labels[v] = bone ? 1 : 0;
        selected += bone ? 1 : 0;
      }
    }
  }
  std::ostringstream range;
  range << params.lowerHu << ":" << params.upperHu;
  if (selected == 0) {
    const auto r = volume.huRange();
    std::ostringstream msg;
    msg << "threshold " << range.str() << " HU selects no voxel (the CT spans " << r[0] << ".."
        << r[1] << " HU" << (params.roiMm || params.roiVoxels ? " before the ROI" : "") << ")";
    throw InputError(msg.str());
  }
  checkCancel(cancel);

  // 4. Closing with a ball (voxel offsets from the spacing).
  if (params.closingRadiusMm > 0) {
    std::vector<std::array<int, 3>> ball;
    std::array<int, 3> r{};
    for (int a = 0; a < 3; ++a)
      r[a] = static_cast<int>(std::floor(params.closingRadiusMm / out.spacing[a]));
    for (int c = -r[2]; c <= r[2]; ++c) {
      for (int b = -r[1]; b <= r[1]; ++b) {
        for (int a = -r[0]; a <= r[0]; ++a) {
          const double d2 = std::pow(a * out.spacing[0], 2) + std::pow(b * out.spacing[1], 2) +
                            std::pow(c * out.spacing[2], 2);
          if ((a || b || c) && d2 <= params.closingRadiusMm * params.closingRadiusMm)
            ball.push_back({a, b, c});
        }
      }
    }
    if (!ball.empty()) {
      out.labels = morph(out, out.labels, ball, true);
      checkCancel(cancel);
      out.labels = morph(out, out.labels, ball, false);
      checkCancel(cancel);
    }
  }

  // 5. Connected components: the largest, or all above the minimum volume.
  std::vector<std::int32_t> id;
  const auto counts = components6(out, out.labels, 1, id);
  std::vector<std::uint8_t> keep(counts.size(), 0);
  if (params.minComponentVolumeMm3 > 0) {
    for (std::size_t c = 0; c < counts.size(); ++c) {
      keep[c] = double(counts[c]) * out.voxelVolume() >= params.minComponentVolumeMm3 ? 1 : 0;
    }
  } else if (!counts.empty()) {
    keep[std::max_element(counts.begin(), counts.end()) - counts.begin()] = 1;
  }
  out.components = static_cast<std::size_t>(std::count(keep.begin(), keep.end(), 1));
  if (out.components == 0) {
    std::ostringstream msg;
    msg << "minComponentVolume " << params.minComponentVolumeMm3
        << " mm3: no bone component is that "
        << "large (largest "
        << double(*std::max_element(counts.begin(), counts.end())) * out.voxelVolume() << " mm3)";
    throw InputError(msg.str());
  }
  for (std::size_t v = 0; v < id.size(); ++v) {
    out.labels[v] = (id[v] >= 0 && keep[static_cast<std::size_t>(id[v])]) ? 1 : 0;
  }
  checkCancel(cancel);

  // 6. Optional cavity filling: background components that do not touch the box boundary.
  if (params.fillCavities) {
    const auto bgCounts = components6(out, out.labels, 0, id);
    std::vector<std::uint8_t> outside(bgCounts.size(), 0);
    for (std::size_t k = 0; k < out.size[2]; ++k) {
      for (std::size_t j = 0; j < out.size[1]; ++j) {
        for (std::size_t i = 0; i < out.size[0]; ++i) {
          const bool border = i == 0 || j == 0 || k == 0 || i + 1 == out.size[0] ||
                              j + 1 == out.size[1] || k + 1 == out.size[2];
          const std::int32_t c = id[out.index(i, j, k)];
          if (border && c >= 0) outside[static_cast<std::size_t>(c)] = 1;
        }
      }
    }
    for (std::size_t v = 0; v < id.size(); ++v) {
      if (id[v] >= 0 && !outside[static_cast<std::size_t>(id[v])]) out.labels[v] = 1;
    }
  }
  out.boneVoxels = static_cast<std::size_t>(std::count(out.labels.begin(), out.labels.end(), 1));
  return out;
}

void writeLabelMap(const LabelMap& labels, const fs::path& file) {
  std::string name = file.filename().string();
  std::transform(name.begin(), name.end(), name.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const auto endsWith = [&](const std::string& s) {
    return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
  };
  const bool nrrd = endsWith(".nrrd") || endsWith(".nhdr");
  const bool nifti = endsWith(".nii") || endsWith(".nii.gz");
  if (!nrrd && !nifti) {
    throw InputError(file.string() + ": unknown label map format (expected .nrrd or .nii.gz)");
  }
  if (endsWith(".nhdr")) {
    throw InputError(file.string() + ": write a single-file .nrrd (detached .nhdr is not atomic)");
  }
  using Image = itk::Image<std::uint8_t, 3>;
  auto image = Image::New();
  detail::allocateLike(labels, image.GetPointer());
  std::copy(labels.labels.begin(), labels.labels.end(), image->GetBufferPointer());
  core::writeAtomically(file, [&](const fs::path& temp) {
    auto writer = itk::ImageFileWriter<Image>::New();
    if (nrrd) {
      writer->SetImageIO(itk::NrrdImageIO::New());
    } else {
      writer->SetImageIO(itk::NiftiImageIO::New());
    }
    writer->SetInput(image);
    writer->SetFileName(temp.string());
    writer->UseCompressionOn();
    try {
      writer->Update();
    } catch (const std::exception& e) {
      throw ProcessingError(file.string() + ": cannot write label map (" + detail::itkMessage(e) +
                            ")");
    }
  });
}

}  // namespace tetdrill::io
