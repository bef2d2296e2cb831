// SPDX-License-Identifier: AGPL-3.0-or-later
#include "phantoms.h"
#include "structure_phantom.h"

#include <gdcmAttribute.h>
#include <gdcmReader.h>
#include <gdcmWriter.h>
#include <itkGDCMImageIO.h>
#include <itkImage.h>
#include <itkImageFileWriter.h>
#include <itkMetaDataObject.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fs = std::filesystem;

namespace tetdrill::test {

fs::path freshDir(const std::string& name) {
  fs::path dir = fs::path(TETDRILL_TEST_OUTPUT) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

Inside shell(const core::Vec3& c, double r0, double r1) {
  return [=](const core::Vec3& p) {
    const double d = std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) +
                               (p[2] - c[2]) * (p[2] - c[2]));
    return d >= r0 && d <= r1;
  };
}

namespace {

float partialVolumeHu(const io::ImageGrid& grid, const Inside& inside, double i, double j,
                      double k) {
  int count = 0;
  for (int a = 0; a < 4; ++a) {
    for (int b = 0; b < 4; ++b) {
      for (int c = 0; c < 4; ++c) {
        const core::Vec3 q{i + (a + 0.5) / 4 - 0.5, j + (b + 0.5) / 4 - 0.5,
                           k + (c + 0.5) / 4 - 0.5};
        count += inside(grid.toPhysical(q)) ? 1 : 0;
      }
    }
  }
  return static_cast<float>(-1000.0 + 2000.0 * count / 64.0);
}

}  // namespace

io::CtVolume makePhantom(const io::ImageGrid& grid, const Inside& inside) {
  io::CtVolume v;
  static_cast<io::ImageGrid&>(v) = grid;
  v.hu.resize(v.numVoxels());
  for (std::size_t k = 0; k < v.size[2]; ++k) {
    for (std::size_t j = 0; j < v.size[1]; ++j) {
      for (std::size_t i = 0; i < v.size[0]; ++i) {
        v.hu[v.index(i, j, k)] = partialVolumeHu(grid, inside, double(i), double(j), double(k));
      }
    }
  }
  return v;
}

namespace {
// A 3-D ITK image with the grid's full geometry, the pixels from `pixel(voxel index)`.
template <typename Pixel, typename F>
typename itk::Image<Pixel, 3>::Pointer itkImageOf(const io::ImageGrid& grid, F pixel) {
  using Image = itk::Image<Pixel, 3>;
  auto image = Image::New();
  typename Image::RegionType region;
  typename Image::SpacingType spacing;
  typename Image::PointType origin;
  typename Image::DirectionType direction;
  for (unsigned a = 0; a < 3; ++a) {
    region.SetSize(a, grid.size[a]);
    spacing[a] = grid.spacing[a];
    origin[a] = grid.origin[a];
    for (unsigned b = 0; b < 3; ++b) direction(a, b) = grid.direction[3 * a + b];
  }
  image->SetRegions(region);
  image->SetSpacing(spacing);
  image->SetOrigin(origin);
  image->SetDirection(direction);
  image->Allocate();
  for (std::size_t i = 0; i < grid.numVoxels(); ++i) image->GetBufferPointer()[i] = pixel(i);
  return image;
}

// The ITK image IO of a file name: .nii* NIfTI, .mh* MetaImage, else NRRD.
itk::ImageIOBase::Pointer imageIoFor(const fs::path& file) {
  const std::string name = file.filename().string();
  if (name.find(".nii") != std::string::npos) return itk::NiftiImageIO::New().GetPointer();
  if (name.find(".mh") != std::string::npos) return itk::MetaImageIO::New().GetPointer();
  return itk::NrrdImageIO::New().GetPointer();
}

template <typename Pixel>
void writeItk(const typename itk::Image<Pixel, 3>::Pointer& image, itk::ImageIOBase* io,
              const fs::path& file) {
  auto writer = itk::ImageFileWriter<itk::Image<Pixel, 3>>::New();
  writer->SetImageIO(io);
  writer->SetInput(image);
  writer->SetFileName(file.string());
  writer->Update();
}
}  // namespace

void writeNifti(const io::CtVolume& volume, const fs::path& file) {
  writeItk<float>(itkImageOf<float>(volume, [&](std::size_t i) { return volume.hu[i]; }),
                  itk::NiftiImageIO::New(), file);
}

void writeLabelImage(const io::LabelVolume& labels, const fs::path& file) {
  writeItk<short>(
      itkImageOf<short>(labels,
                        [&](std::size_t i) { return static_cast<short>(labels.layers[0][i]); }),
      imageIoFor(file), file);
}

void writeDicomSeries(const io::CtVolume& volume, const fs::path& folder, double slope,
                      double intercept, const std::string& seriesUid,
                      const std::vector<double>& slicePositions, const Inside& inside) {
  using Image = itk::Image<std::int16_t, 3>;
  const std::size_t nz = slicePositions.empty() ? volume.size[2] : slicePositions.size();
  core::Vec3 row{volume.direction[0], volume.direction[3], volume.direction[6]};
  core::Vec3 col{volume.direction[1], volume.direction[4], volume.direction[7]};
  for (std::size_t k = 0; k < nz; ++k) {
    const double z = slicePositions.empty() ? double(k) * volume.spacing[2] : slicePositions[k];
    const double kIndex = z / volume.spacing[2];  // continuous slice index in the volume grid
    auto image = Image::New();
    Image::RegionType region;
    region.SetSize(0, volume.size[0]);
    region.SetSize(1, volume.size[1]);
    region.SetSize(2, 1);
    image->SetRegions(region);
    Image::SpacingType spacing;
    spacing[0] = volume.spacing[0];
    spacing[1] = volume.spacing[1];
    spacing[2] = volume.spacing[2];
    image->SetSpacing(spacing);
    const core::Vec3 p = volume.toPhysical({0, 0, kIndex});
    Image::PointType origin;
    Image::DirectionType direction;
    for (unsigned a = 0; a < 3; ++a) {
      origin[a] = p[a];
      for (unsigned b = 0; b < 3; ++b) direction(a, b) = volume.direction[3 * a + b];
    }
    image->SetOrigin(origin);
    image->SetDirection(direction);
    image->Allocate();
    std::int16_t* out = image->GetBufferPointer();
    for (std::size_t j = 0; j < volume.size[1]; ++j) {
      for (std::size_t i = 0; i < volume.size[0]; ++i) {
        const float hu = inside ? partialVolumeHu(volume, inside, double(i), double(j), kIndex)
                                : volume.hu[volume.index(i, j, k)];
        out[i + volume.size[0] * j] =
            static_cast<std::int16_t>(std::lround((hu - intercept) / slope));
      }
    }
    auto io = itk::GDCMImageIO::New();
    itk::MetaDataDictionary& dict = io->GetMetaDataDictionary();
    std::ostringstream ipp, iop;
    ipp.precision(10);
    iop.precision(10);
    ipp << p[0] << "\\" << p[1] << "\\" << p[2];
    iop << row[0] << "\\" << row[1] << "\\" << row[2] << "\\" << col[0] << "\\" << col[1] << "\\"
        << col[2];
    itk::EncapsulateMetaData<std::string>(dict, "0008|0060", "CT");
    itk::EncapsulateMetaData<std::string>(dict, "0028|0004", "MONOCHROME2");
    itk::EncapsulateMetaData<std::string>(dict, "0008|0016", "1.2.840.10008.5.1.4.1.1.2");
    itk::EncapsulateMetaData<std::string>(dict, "0008|103e", "PHANTOM SHELL");
    itk::EncapsulateMetaData<std::string>(dict, "0020|000e", seriesUid);
    itk::EncapsulateMetaData<std::string>(dict, "0020|000d", "1.2.826.0.1.3680043.2.1125.1.1");
    itk::EncapsulateMetaData<std::string>(dict, "0008|0018",
                                          seriesUid + "." + std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(dict, "0020|0013", std::to_string(k + 1));
    itk::EncapsulateMetaData<std::string>(dict, "0020|0032", ipp.str());
    itk::EncapsulateMetaData<std::string>(dict, "0020|0037", iop.str());
    io->KeepOriginalUIDOn();
    auto writer = itk::ImageFileWriter<Image>::New();
    writer->SetImageIO(io);
    writer->SetInput(image);
    // Reverse file-name order so that the loader cannot rely on it.
    writer->UseInputMetaDataDictionaryOff();
    const fs::path file = folder / ("slice" + std::to_string(1000 - k) + ".dcm");
    writer->SetFileName(file.string());
    writer->Update();
    // ITK would treat the pixels as rescaled values and invert the rescale itself if it saw the
    // tags: write the stored values raw, then add Rescale Slope/Intercept with GDCM.
    gdcm::Reader reader;
    reader.SetFileName(file.c_str());
    if (!reader.Read()) throw std::runtime_error("cannot re-read " + file.string());
    gdcm::DataSet& ds = reader.GetFile().GetDataSet();
    gdcm::Attribute<0x0028, 0x1052> at;
    at.SetValue(intercept);
    ds.Replace(at.GetAsDataElement());
    gdcm::Attribute<0x0028, 0x1053> as;
    as.SetValue(slope);
    ds.Replace(as.GetAsDataElement());
    gdcm::Writer w;
    w.SetFile(reader.GetFile());
    w.SetFileName(file.c_str());
    if (!w.Write()) throw std::runtime_error("cannot rewrite " + file.string());
  }
}

Moments moments(const core::TetMesh& mesh) {
  Moments m;
  // Exact for the centroid; second moments from the tet's 4 vertices and centroid (the
  // covariance of a uniform tet is (sum v v^T + 16 c c^T) / 20 about the origin).
  std::array<double, 9> second{};
  for (const auto& t : mesh.tets) {
    const auto a = mesh.point(t[0]), b = mesh.point(t[1]), c = mesh.point(t[2]),
               d = mesh.point(t[3]);
    const double v = core::signedVolume(a, b, c, d);
    core::Vec3 g{};
    for (int k = 0; k < 3; ++k) g[k] = 0.25 * (a[k] + b[k] + c[k] + d[k]);
    m.volume += v;
    for (int k = 0; k < 3; ++k) m.centroid[k] += v * g[k];
    for (int r = 0; r < 3; ++r) {
      for (int s = 0; s < 3; ++s) {
        double sum = a[r] * a[s] + b[r] * b[s] + c[r] * c[s] + d[r] * d[s] + 16 * g[r] * g[s];
        second[3 * r + s] += v * sum / 20.0;
      }
    }
  }
  for (int k = 0; k < 3; ++k) m.centroid[k] /= m.volume;
  for (int r = 0; r < 3; ++r) {
    for (int s = 0; s < 3; ++s) {
      m.covariance[3 * r + s] = second[3 * r + s] / m.volume - m.centroid[r] * m.centroid[s];
    }
  }
  return m;
}

}  // namespace tetdrill::test
