// SPDX-License-Identifier: AGPL-3.0-or-later
// CT loading. DICOM is read slice by slice with GDCM (which ITK ships) so that the stack geometry
// can be checked and, when the slices are not evenly spaced or are tilted, resampled explicitly.
#include "tetdrill/io/ct_volume.h"

#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmScanner.h>
#include <gdcmTag.h>
#include <gdcmTrace.h>
#include <itkImageFileReader.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "itk_util.h"
#include "small_linalg.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"

namespace tetdrill::io {

namespace fs = std::filesystem;

// ---- ImageGrid / CtVolume ---------------------------------------------------------------------

core::Vec3 ImageGrid::toPhysical(const core::Vec3& ijk) const {
  core::Vec3 p = origin;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p[r] += direction[3 * r + c] * spacing[c] * ijk[c];
  }
  return p;
}

core::Vec3 ImageGrid::toIndex(const core::Vec3& p) const {
  linalg::Mat3d m;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m(r, c) = direction[3 * r + c] * spacing[c];
  }
  const linalg::Vec3d d(p[0] - origin[0], p[1] - origin[1], p[2] - origin[2]);
  const linalg::Vec3d q = m.inverse() * d;
  return {q[0], q[1], q[2]};
}

bool ImageGrid::sameGeometry(const ImageGrid& o) const {
  if (size != o.size) return false;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(spacing[a] - o.spacing[a]) > 1e-6 || std::abs(origin[a] - o.origin[a]) > 1e-6) {
      return false;
    }
  }
  for (int a = 0; a < 9; ++a) {
    if (std::abs(direction[a] - o.direction[a]) > 1e-6) return false;
  }
  return true;
}

float CtVolume::sampleIndex(const core::Vec3& ijk) const {
  std::array<std::size_t, 3> i0{};
  std::array<double, 3> t{};
  for (int a = 0; a < 3; ++a) {
    const double maxIndex = static_cast<double>(size[a] - 1);
    const double x = std::clamp(ijk[a], 0.0, maxIndex);
    const double f = std::min(std::floor(x), std::max(maxIndex - 1.0, 0.0));
    i0[a] = static_cast<std::size_t>(f);
    t[a] = size[a] > 1 ? x - f : 0.0;
  }
  double value = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1.0;
    std::array<std::size_t, 3> c{};
    for (int a = 0; a < 3; ++a) {
      const bool hi = ((corner >> a) & 1) != 0;
      if (hi && size[a] == 1) {
        w = 0.0;
        break;
      }
      c[a] = i0[a] + (hi ? 1 : 0);
      w *= hi ? t[a] : 1.0 - t[a];
    }
    if (w != 0.0) value += w * hu[index(c[0], c[1], c[2])];
  }
  return static_cast<float>(value);
}

std::array<float, 2> CtVolume::huRange() const {
  if (hu.empty()) return {0.f, 0.f};
  const auto [lo, hi] = std::minmax_element(hu.begin(), hu.end());
  return {*lo, *hi};
}

namespace detail {

std::string itkMessage(const std::exception& e) {
  std::string text = e.what();
  if (const auto* itkE = dynamic_cast<const itk::ExceptionObject*>(&e)) {
    text = itkE->GetDescription();
  }
  // Drop ITK's "ITK ERROR: ClassName(0x...): " prefix.
  if (const auto pos = text.find("): "); pos != std::string::npos && pos < 80) {
    text = text.substr(pos + 3);
  }
  for (char& c : text) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  while (!text.empty() && text.back() == ' ') text.pop_back();
  if (text.size() > 300) text = text.substr(0, 300) + "...";
  return text;
}

}  // namespace detail

namespace {

std::string trim(const char* value) {
  std::string s = value != nullptr ? value : "";
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
  std::size_t b = 0;
  while (b < s.size() && s[b] == ' ') ++b;
  return s.substr(b);
}

std::vector<double> parseNumbers(const std::string& s) {
  std::vector<double> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, '\\')) {
    try {
      out.push_back(std::stod(item));
    } catch (const std::exception&) {
      return {};
    }
  }
  return out;
}

using Vec = linalg::Vec3d;

// ---- file formats read by ITK in one go ---------------------------------------------------------

// ITK's NIfTI reader accepts files whose voxel data end early (it leaves the rest unset): check
// that the file holds every byte the header announces.
void checkNiftiComplete(const fs::path& file, const std::string& ext, const itk::ImageIOBase& io) {
  const std::uintmax_t expected = io.GetImageSizeInBytes() + 348;  // header is at least 348 bytes
  std::uintmax_t have = 0;
  if (ext == ".nii.gz") {
    gzFile gz = gzopen(file.c_str(), "rb");
    if (gz == nullptr) throw InputError(file.string() + ": cannot open");
    std::vector<char> buffer(1 << 20);
    int n = 0;
    while ((n = gzread(gz, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) have += n;
    int err = Z_OK;
    gzerror(gz, &err);
    gzclose(gz);
    if (n < 0 || (err != Z_OK && err != Z_STREAM_END)) {
      throw InputError(file.string() + ": corrupt or truncated gzip stream");
    }
  } else {
    have = fs::file_size(file);
  }
  if (have < expected) {
    throw InputError(file.string() + ": truncated NIfTI file (" + std::to_string(have) +
                     " bytes, the header announces at least " + std::to_string(expected) + ")");
  }
}

CtVolume loadItkFile(const fs::path& file, const std::string& ext) {
  using Image = itk::Image<float, 3>;
  auto reader = itk::ImageFileReader<Image>::New();
  CtVolume volume;
  if (ext == ".nii" || ext == ".nii.gz") {
    reader->SetImageIO(itk::NiftiImageIO::New());
    volume.format = "NIfTI";
  } else if (ext == ".nrrd" || ext == ".nhdr") {
    reader->SetImageIO(itk::NrrdImageIO::New());
    volume.format = "NRRD";
  } else {
    reader->SetImageIO(itk::MetaImageIO::New());
    volume.format = "MetaImage";
  }
  reader->SetFileName(file.string());
  try {
    reader->Update();
  } catch (const std::exception& e) {
    throw InputError(file.string() + ": cannot read " + volume.format + " image (" +
                     detail::itkMessage(e) + ")");
  }
  const Image* image = reader->GetOutput();
  if (volume.format == "NIfTI") checkNiftiComplete(file, ext, *reader->GetImageIO());
  if (image->GetNumberOfComponentsPerPixel() != 1) {
    throw InputError(file.string() + ": not a scalar image");
  }
  detail::gridFromItk(image, volume);
  if (volume.numVoxels() == 0) throw InputError(file.string() + ": empty image");
  if (volume.size[2] < 2) throw InputError(file.string() + ": a single slice is not a volume");
  volume.hu.assign(image->GetBufferPointer(), image->GetBufferPointer() + volume.numVoxels());
  return volume;
}

// ---- DICOM series
// --------------------------------------------------------------------------------

const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kPosition(0x0020, 0x0032);
const gdcm::Tag kOrientation(0x0020, 0x0037);
const gdcm::Tag kModality(0x0008, 0x0060);
const gdcm::Tag kDescription(0x0008, 0x103e);

struct Slice {
  std::string file;
  Vec position;
  Vec row, col;    // direction cosines (IOP)
  double s = 0.0;  // position along the normal
  std::size_t nx = 0, ny = 0;
  double dx = 1.0, dy = 1.0;
  std::vector<float> pixels;
};

// Start of the Pixel Data value (7FE0,0010) in the file bytes, or npos: the last occurrence of the
// tag (it is the last element in practice), explicit VR (OB/OW/OD/OF + 2 reserved bytes + 4-byte
// length) or implicit VR (4-byte length).
std::size_t pixelDataStart(const std::string& bytes) {
  static const std::string kTag("\xE0\x7F\x10\x00", 4);
  const std::size_t pos = bytes.rfind(kTag);
  if (pos == std::string::npos) return pos;
  if (pos + 6 <= bytes.size()) {
    const std::string vr = bytes.substr(pos + 4, 2);
    if (vr == "OB" || vr == "OW" || vr == "OD" || vr == "OF") return pos + 12;
  }
  return pos + 8;
}

// Decodes one slice with GDCM (any transfer syntax GDCM supports, JPEG 2000 included) and applies
// Rescale Slope/Intercept. GDCM accepts files whose pixel data end early, so uncompressed pixel
// data are checked against the file size first.
void readSlicePixels(Slice& slice) {
  const auto fail = [&](const std::string& why) {
    return InputError(slice.file + ": cannot decode pixel data (" + why + ")");
  };
  gdcm::ImageReader reader;
  reader.SetFileName(slice.file.c_str());
  if (!reader.Read()) throw fail("not a readable DICOM image: truncated or corrupt");
  const gdcm::Image& image = reader.GetImage();
  const gdcm::TransferSyntax& ts = image.GetTransferSyntax();
  const char* tsName = gdcm::TransferSyntax::GetTSString(ts);
  const std::string tsText = tsName != nullptr ? tsName : "unknown transfer syntax";
  if (image.GetNumberOfDimensions() == 3 && image.GetDimension(2) > 1) {
    throw InputError(slice.file + ": multi-frame images are not supported (" +
                     std::to_string(image.GetDimension(2)) + " frames)");
  }
  const gdcm::PixelFormat& pf = image.GetPixelFormat();
  if (pf.GetSamplesPerPixel() != 1) throw fail("not a greyscale image");
  const unsigned long length = image.GetBufferLength();
  if (const gdcm::ByteValue* bytes = image.GetDataElement().GetByteValue()) {
    std::ifstream in(slice.file, std::ios::binary);
    const std::string content((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
    const std::size_t start = pixelDataStart(content);
    const std::size_t available =
        start == std::string::npos || start > content.size() ? 0 : content.size() - start;
    if (available < length || bytes->GetLength() < length) {
      throw fail("truncated: " + std::to_string(available) + " of " + std::to_string(length) +
                 " pixel bytes");
    }
  } else if (image.GetDataElement().IsEmpty()) {
    throw fail("no Pixel Data element");
  }
  std::vector<char> buffer(length);
  if (!image.GetBuffer(buffer.data())) throw fail("transfer syntax " + tsText + " not decodable");
  slice.nx = image.GetDimension(0);
  slice.ny = image.GetDimension(1);
  slice.dx = image.GetSpacing(0);
  slice.dy = image.GetSpacing(1);
  const std::size_t n = slice.nx * slice.ny;
  const double slope = image.GetSlope(), intercept = image.GetIntercept();
  slice.pixels.resize(n);
  const auto convert = [&](auto tag) {
    using T = decltype(tag);
    if (buffer.size() < n * sizeof(T)) throw fail("pixel data shorter than the image");
    for (std::size_t i = 0; i < n; ++i) {
      T v;
      std::memcpy(&v, buffer.data() + i * sizeof(T), sizeof(T));
      slice.pixels[i] = static_cast<float>(double(v) * slope + intercept);
    }
  };
  switch (pf.GetScalarType()) {
    case gdcm::PixelFormat::UINT8:
      convert(std::uint8_t{});
      break;
    case gdcm::PixelFormat::INT8:
      convert(std::int8_t{});
      break;
    case gdcm::PixelFormat::UINT12:
    case gdcm::PixelFormat::UINT16:
      convert(std::uint16_t{});
      break;
    case gdcm::PixelFormat::INT12:
    case gdcm::PixelFormat::INT16:
      convert(std::int16_t{});
      break;
    case gdcm::PixelFormat::UINT32:
      convert(std::uint32_t{});
      break;
    case gdcm::PixelFormat::INT32:
      convert(std::int32_t{});
      break;
    case gdcm::PixelFormat::FLOAT32:
      convert(float{});
      break;
    case gdcm::PixelFormat::FLOAT64:
      convert(double{});
      break;
    default:
      throw fail("unsupported pixel format");
  }
}

// Bilinear sample of a slice at continuous pixel coordinates (u along rows, v along columns);
// nullopt outside the slice (more than half a pixel beyond the edge).
bool sampleSlice(const Slice& s, double u, double v, double& out) {
  if (u < -0.5 || v < -0.5 || u > static_cast<double>(s.nx) - 0.5 ||
      v > static_cast<double>(s.ny) - 0.5) {
    return false;
  }
  u = std::clamp(u, 0.0, static_cast<double>(s.nx - 1));
  v = std::clamp(v, 0.0, static_cast<double>(s.ny - 1));
  const std::size_t u0 = std::min(static_cast<std::size_t>(u), s.nx > 1 ? s.nx - 2 : 0);
  const std::size_t v0 = std::min(static_cast<std::size_t>(v), s.ny > 1 ? s.ny - 2 : 0);
  const double tu = s.nx > 1 ? u - static_cast<double>(u0) : 0.0;
  const double tv = s.ny > 1 ? v - static_cast<double>(v0) : 0.0;
  const std::size_t u1 = std::min(u0 + 1, s.nx - 1), v1 = std::min(v0 + 1, s.ny - 1);
  const auto at = [&](std::size_t a, std::size_t b) { return double(s.pixels[a + s.nx * b]); };
  out = (1 - tv) * ((1 - tu) * at(u0, v0) + tu * at(u1, v0)) +
        tv * ((1 - tu) * at(u0, v1) + tu * at(u1, v1));
  return true;
}

CtVolume loadDicomFolder(const fs::path& folder, const LoadOptions& options) {
  // GDCM prints a warning per private tag it does not know (several per slice): keep quiet.
  static std::once_flag quiet;
  std::call_once(quiet, [] {
    gdcm::Trace::WarningOff();
    gdcm::Trace::DebugOff();
  });
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (entry.is_regular_file(ec)) files.push_back(entry.path().string());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(folder.string() + ": empty folder (no DICOM files)");

  gdcm::Scanner scanner;
  for (const gdcm::Tag& t : {kSeriesUid, kPosition, kOrientation, kModality, kDescription}) {
    scanner.AddTag(t);
  }
  if (!scanner.Scan(files)) throw InputError(folder.string() + ": cannot scan DICOM files");
  std::map<std::string, std::vector<std::string>> bySeries;
  for (const auto& f : files) {
    if (!scanner.IsKey(f.c_str())) continue;
    const std::string uid = trim(scanner.GetValue(f.c_str(), kSeriesUid));
    bySeries[uid].push_back(f);
  }
  if (bySeries.empty()) throw InputError(folder.string() + ": no DICOM files in the folder");

  CtVolume volume;
  volume.format = "DICOM";
  std::string uid;
  if (!options.seriesUid.empty()) {
    if (bySeries.count(options.seriesUid) == 0) {
      throw InputError(folder.string() + ": no series with Series Instance UID " +
                       options.seriesUid + " (" + std::to_string(bySeries.size()) +
                       " series in the folder)");
    }
    uid = options.seriesUid;
  } else {
    std::size_t best = 0;
    for (const auto& [u, list] : bySeries) {
      if (list.size() > best) {
        best = list.size();
        uid = u;
      }
    }
    if (bySeries.size() > 1) {
      volume.notes.push_back(std::to_string(bySeries.size()) +
                             " series in the folder; using the one with the most slices (" +
                             std::to_string(best) + "), Series Instance UID " + uid +
                             " (another can be chosen by its Series Instance UID)");
    }
  }
  const auto& seriesFiles = bySeries[uid];
  if (seriesFiles.size() < 2) {
    throw InputError(folder.string() + ": series " + uid +
                     " has a single slice; a volume needs at least two");
  }
  volume.seriesUid = uid;
  volume.modality = trim(scanner.GetValue(seriesFiles.front().c_str(), kModality));
  volume.seriesDescription = trim(scanner.GetValue(seriesFiles.front().c_str(), kDescription));

  // Geometry of every slice from the header.
  std::vector<Slice> slices(seriesFiles.size());
  for (std::size_t i = 0; i < seriesFiles.size(); ++i) {
    Slice& s = slices[i];
    s.file = seriesFiles[i];
    const auto ipp = parseNumbers(trim(scanner.GetValue(s.file.c_str(), kPosition)));
    const auto iop = parseNumbers(trim(scanner.GetValue(s.file.c_str(), kOrientation)));
    if (ipp.size() != 3 || iop.size() != 6) {
      throw InputError(s.file +
                       ": missing or bad Image Position/Orientation (Patient) (0020,0032/0037)");
    }
    s.position = Vec(ipp[0], ipp[1], ipp[2]);
    s.row = Vec(iop[0], iop[1], iop[2]).normalized();
    s.col = Vec(iop[3], iop[4], iop[5]).normalized();
  }
  const Vec row = slices.front().row, col = slices.front().col;
  const Vec normal = row.cross(col).normalized();
  for (const auto& s : slices) {
    if ((s.row - row).norm() > 1e-4 || (s.col - col).norm() > 1e-4) {
      throw InputError(s.file + ": mixed orientations in series " + uid +
                       " (Image Orientation (Patient) differs from " + slices.front().file + ")");
    }
  }
  for (auto& s : slices) s.s = s.position.dot(normal);
  std::sort(slices.begin(), slices.end(), [](const Slice& a, const Slice& b) { return a.s < b.s; });
  for (std::size_t i = 1; i < slices.size(); ++i) {
    if (slices[i].s - slices[i - 1].s < 1e-4) {
      throw InputError(slices[i].file + ": two slices at the same position (" + slices[i - 1].file +
                       ") in series " + uid);
    }
  }

  // Pixels (HU: GDCM applies Rescale Slope/Intercept of each file).
  for (auto& s : slices) {
    readSlicePixels(s);
    const Slice& first = slices.front();
    if (s.nx != first.nx || s.ny != first.ny) {
      throw InputError(s.file + ": mixed sizes in series " + uid + " (" + std::to_string(s.nx) +
                       "x" + std::to_string(s.ny) + " vs " + std::to_string(first.nx) + "x" +
                       std::to_string(first.ny) + ")");
    }
    if (std::abs(s.dx - first.dx) > 1e-4 || std::abs(s.dy - first.dy) > 1e-4) {
      throw InputError(s.file + ": mixed pixel spacing in series " + uid);
    }
  }

  // Stack geometry: gaps along the normal and in-plane drift (gantry tilt).
  const Slice& first = slices.front();
  std::vector<double> gaps;
  double largestGap = 0.0;
  std::size_t largestAt = 0;
  double drift = 0.0;
  for (std::size_t i = 1; i < slices.size(); ++i) {
    const double g = slices[i].s - slices[i - 1].s;
    gaps.push_back(g);
    if (g > largestGap) {
      largestGap = g;
      largestAt = i;
    }
    const Vec d = slices[i].position - first.position;
    drift = std::max(drift, (d - d.dot(normal) * normal).norm());
  }
  std::vector<double> sorted = gaps;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted[sorted.size() / 2];
  const double smallestGap = *std::min_element(gaps.begin(), gaps.end());
  const bool uneven = (largestGap - median) > options.gapTolerance * median ||
                      (median - smallestGap) > options.gapTolerance * median;
  const bool tilted = drift > options.gapTolerance * std::min(first.dx, first.dy);

  volume.spacing = {first.dx, first.dy, median};
  volume.origin = {first.position[0], first.position[1], first.position[2]};
  for (int r = 0; r < 3; ++r) {
    volume.direction[3 * r + 0] = row[r];
    volume.direction[3 * r + 1] = col[r];
    volume.direction[3 * r + 2] = normal[r];
  }
  volume.size = {first.nx, first.ny, slices.size()};
  const std::size_t plane = first.nx * first.ny;

  if (!uneven && !tilted) {
    // Regular stack: every gap equals the median within tolerance; spacing is the mean gap.
    volume.spacing[2] = (slices.back().s - first.s) / static_cast<double>(slices.size() - 1);
    volume.hu.resize(plane * slices.size());
    for (std::size_t k = 0; k < slices.size(); ++k) {
      std::copy(slices[k].pixels.begin(), slices[k].pixels.end(), volume.hu.begin() + k * plane);
    }
    return volume;
  }

  // Irregular stack: resample onto an orthogonal grid (row, col, normal) with the median gap.
  const double extent = slices.back().s - first.s;
  const std::size_t nz = static_cast<std::size_t>(std::floor(extent / median + 1e-6)) + 1;
  volume.size[2] = nz;
  volume.hu.assign(plane * nz, 0.f);
  float padding = std::numeric_limits<float>::max();
  for (const auto& s : slices) {
    padding = std::min(padding, *std::min_element(s.pixels.begin(), s.pixels.end()));
  }
  std::size_t b = 1;
  for (std::size_t k = 0; k < nz; ++k) {
    const double sk = first.s + static_cast<double>(k) * median;
    while (b + 1 < slices.size() && slices[b].s < sk) ++b;
    const Slice& s0 = slices[b - 1];
    const Slice& s1 = slices[b];
    const double t = std::clamp((sk - s0.s) / (s1.s - s0.s), 0.0, 1.0);
    for (std::size_t j = 0; j < first.ny; ++j) {
      for (std::size_t i = 0; i < first.nx; ++i) {
        const Vec p = first.position + static_cast<double>(i) * first.dx * row +
                      static_cast<double>(j) * first.dy * col + (sk - first.s) * normal;
        double v0 = 0, v1 = 0;
        const Vec d0 = p - s0.position, d1 = p - s1.position;
        const bool in0 = sampleSlice(s0, d0.dot(row) / s0.dx, d0.dot(col) / s0.dy, v0);
        const bool in1 = sampleSlice(s1, d1.dot(row) / s1.dx, d1.dot(col) / s1.dy, v1);
        double v = padding;
        if (in0 && in1) {
          v = (1 - t) * v0 + t * v1;
        } else if (in0 || in1) {
          v = in0 ? v0 : v1;
        }
        volume.hu[i + first.nx * (j + first.ny * k)] = static_cast<float>(v);
      }
    }
  }
  std::ostringstream note;
  note.precision(4);
  if (uneven) {
    note << "slices are unevenly spaced (largest gap " << largestGap << " mm between "
         << fs::path(slices[largestAt - 1].file).filename().string() << " and "
         << fs::path(slices[largestAt].file).filename().string() << ", median " << median << " mm)";
  }
  if (tilted) {
    note << (uneven ? "; " : "") << "gantry tilt (slice origins drift " << drift << " mm in-plane)";
  }
  note << ": resampled onto a regular grid of " << nz << " slices, " << median << " mm apart";
  volume.notes.push_back(note.str());
  return volume;
}

}  // namespace

CtVolume loadCt(const fs::path& input, const LoadOptions& options) {
  std::error_code ec;
  if (!fs::exists(input, ec)) throw InputError(input.string() + ": no such file or folder");
  CtVolume volume;
  if (fs::is_directory(input, ec)) {
    volume = loadDicomFolder(input, options);
  } else {
    const std::string name = core::toLower(input.filename().string());
    const auto endsWith = [&](const char* suffix) {
      const std::string s = suffix;
      return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    std::string ext;
    for (const char* e : {".nii.gz", ".nii", ".nrrd", ".nhdr", ".mha", ".mhd"}) {
      if (endsWith(e)) {
        ext = e;
        break;
      }
    }
    if (ext.empty()) {
      throw InputError(input.string() +
                       ": unknown CT format (expected a DICOM folder, .nii, .nii.gz, .nrrd, "
                       ".nhdr, .mha or .mhd)");
    }
    if (fs::file_size(input, ec) == 0) throw InputError(input.string() + ": empty file");
    volume = loadItkFile(input, ext);
  }
  for (float v : volume.hu) {
    if (!std::isfinite(v)) throw InputError(input.string() + ": voxel values are not finite");
  }
  if (options.huOffset != 0.0) {
    const float offset = static_cast<float>(options.huOffset);
    for (float& v : volume.hu) v += offset;
  }
  return volume;
}

}  // namespace tetdrill::io
