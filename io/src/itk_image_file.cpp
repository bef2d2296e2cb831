// SPDX-License-Identifier: AGPL-3.0-or-later
// CT files read by ITK in one go (NIfTI, NRRD, MetaImage). ITK accepts some broken files without
// an error (a NIfTI with a bad magic is read as Analyze 7.5, which has no orientation; a NIfTI
// or MetaImage whose voxel data end early is filled up silently; a zero dimension becomes a
// slab), so the headers and the data sizes are checked here first, without ITK.
#include <itkImageFileReader.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>

#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "itk_util.h"
#include "library_capture.h"
#include "tetdrill/core/error.h"

namespace tetdrill::io::detail {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail(const fs::path& file, const std::string& why) {
  throw InputError(file.string() + ": " + why);
}

std::string printable(const char* bytes, std::size_t n) {
  std::string out;
  for (std::size_t i = 0; i < n; ++i) {
    const auto c = static_cast<unsigned char>(bytes[i]);
    if (std::isprint(c) != 0) {
      out += static_cast<char>(c);
    } else {
      char hex[8];
      std::snprintf(hex, sizeof hex, "\\x%02x", c);
      out += hex;
    }
  }
  return out;
}

// First `n` bytes of a file (decompressed when gz); fewer when the file is shorter.
std::string headBytes(const fs::path& file, bool gz, std::size_t n) {
  std::string out(n, '\0');
  if (gz) {
    gzFile f = gzopen(file.c_str(), "rb");
    if (f == nullptr) fail(file, "cannot open");
    const int got = gzread(f, out.data(), static_cast<unsigned>(n));
    gzclose(f);
    out.resize(got > 0 ? static_cast<std::size_t>(got) : 0);
  } else {
    std::ifstream in(file, std::ios::binary);
    if (!in) fail(file, "cannot open");
    in.read(out.data(), static_cast<std::streamsize>(n));
    out.resize(static_cast<std::size_t>(in.gcount()));
  }
  return out;
}

template <typename T>
T readField(const std::string& h, std::size_t offset, bool swap) {
  T v;
  std::memcpy(&v, h.data() + offset, sizeof(T));
  if (swap) {
    auto* b = reinterpret_cast<unsigned char*>(&v);
    std::reverse(b, b + sizeof(T));
  }
  return v;
}

// Refuses NIfTI headers ITK would misread: no NIfTI-1/2 magic (ITK falls back to Analyze 7.5),
// bad dim[0], or a dimension below 1.
void checkNiftiHeader(const fs::path& file, bool gz) {
  const std::string h = headBytes(file, gz, 540);
  if (h.size() < 348) {
    fail(file, "truncated NIfTI header (" + std::to_string(h.size()) + " of 348 bytes)");
  }
  const auto size32 = readField<std::int32_t>(h, 0, false);
  const auto sizeSwapped = readField<std::int32_t>(h, 0, true);
  const bool v1 = size32 == 348 || sizeSwapped == 348;
  const bool v2 = size32 == 540 || sizeSwapped == 540;
  if (!v1 && !v2) {
    fail(file, "not a NIfTI file (header size field " + std::to_string(size32) +
                   ", expected 348 or 540)");
  }
  const bool swap = v1 ? size32 != 348 : size32 != 540;
  if (v2 && h.size() < 540) {
    fail(file, "truncated NIfTI-2 header (" + std::to_string(h.size()) + " of 540 bytes)");
  }
  const std::size_t magicAt = v1 ? 344 : 4;
  const char* expected = v1 ? "n+1" : "n+2";
  if (std::memcmp(h.data() + magicAt, expected, 4) != 0) {
    fail(file, "bad NIfTI magic \"" + printable(h.data() + magicAt, 4) + "\" (expected \"" +
                   expected + "\"); not read as an Analyze 7.5 file, which has no orientation");
  }
  std::array<std::int64_t, 8> dim{};
  for (std::size_t i = 0; i < 8; ++i) {
    dim[i] = v1 ? readField<std::int16_t>(h, 40 + 2 * i, swap)
                : readField<std::int64_t>(h, 16 + 8 * i, swap);
  }
  if (dim[0] < 1 || dim[0] > 7) {
    fail(file, "bad NIfTI header: dim[0] is " + std::to_string(dim[0]) + " (expected 1..7)");
  }
  for (std::int64_t i = 1; i <= dim[0]; ++i) {
    if (dim[static_cast<std::size_t>(i)] < 1) {
      fail(file, "bad NIfTI header: dimension " + std::to_string(i) + " is " +
                     std::to_string(dim[static_cast<std::size_t>(i)]) + " (must be at least 1)");
    }
  }
}

// ITK's NIfTI reader accepts files whose voxel data end early (it leaves the rest unset): check
// that the file holds every byte the header announces.
void checkNiftiComplete(const fs::path& file, bool gz, const itk::ImageIOBase& io) {
  const std::uintmax_t expected = io.GetImageSizeInBytes() + 348;  // header is at least 348 bytes
  std::uintmax_t have = 0;
  if (gz) {
    gzFile f = gzopen(file.c_str(), "rb");
    if (f == nullptr) fail(file, "cannot open");
    std::vector<char> buffer(1 << 20);
    int n = 0;
    while ((n = gzread(f, buffer.data(), static_cast<unsigned>(buffer.size()))) > 0) have += n;
    int err = Z_OK;
    gzerror(f, &err);
    gzclose(f);
    if (n < 0 || (err != Z_OK && err != Z_STREAM_END))
      fail(file, "corrupt or truncated gzip stream");
  } else {
    have = fs::file_size(file);
  }
  if (have < expected) {
    fail(file, "truncated NIfTI file (" + std::to_string(have) +
                   " bytes, the header announces at least " + std::to_string(expected) + ")");
  }
}

// Bytes a zlib stream inflates to, reading `file` from `offset`; -1 when the stream is corrupt
// or ends before its end marker.
std::int64_t inflatedSize(const fs::path& file, std::uintmax_t offset) {
  std::ifstream in(file, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(offset));
  z_stream z{};
  if (inflateInit(&z) != Z_OK) return -1;
  std::vector<unsigned char> src(1 << 16), dst(1 << 18);
  std::int64_t total = 0;
  int rc = Z_OK;
  while (rc != Z_STREAM_END) {
    if (z.avail_in == 0) {
      in.read(reinterpret_cast<char*>(src.data()), static_cast<std::streamsize>(src.size()));
      z.avail_in = static_cast<unsigned>(in.gcount());
      z.next_in = src.data();
      if (z.avail_in == 0) break;
    }
    z.next_out = dst.data();
    z.avail_out = static_cast<unsigned>(dst.size());
    rc = inflate(&z, Z_NO_FLUSH);
    if (rc != Z_OK && rc != Z_STREAM_END) break;
    total += static_cast<std::int64_t>(dst.size() - z.avail_out);
  }
  inflateEnd(&z);
  return rc == Z_STREAM_END ? total : -1;
}

// `pattern` with its one %d (or %0Nd) replaced by `i`; anything else in a file pattern is refused
// (the header is untrusted text, never a printf format).
std::string formatIndex(const fs::path& file, const std::string& pattern, long long i) {
  const auto pct = pattern.find('%');
  std::size_t end = pct + 1;
  bool zero = false;
  if (end < pattern.size() && pattern[end] == '0') zero = true;
  std::size_t width = 0;
  while (end < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[end])) != 0) {
    width = std::min<std::size_t>(width * 10 + static_cast<std::size_t>(pattern[end] - '0'), 99);
    ++end;
  }
  if (end >= pattern.size() || pattern[end] != 'd' || pattern.find('%', end) != std::string::npos) {
    fail(file, "MetaImage file pattern \"" + pattern + "\" is not of the form name%d");
  }
  std::string number = std::to_string(i);
  if (number.size() < width) number.insert(0, width - number.size(), zero ? '0' : ' ');
  return pattern.substr(0, pct) + number + pattern.substr(end + 1);
}

// MetaIO prints "data not read completely" on std::cerr and ITK goes on with the image: check
// the header's DimSize/ElementType against the data file(s) first.
void checkMetaImageData(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) fail(file, "cannot open");
  std::map<std::string, std::string> keys;
  std::string line;
  std::uintmax_t dataOffset = 0;
  while (std::getline(in, line) && keys.size() < 64) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq), value = line.substr(eq + 1);
    const auto strip = [](std::string& s) {
      while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())) != 0) s.pop_back();
      std::size_t b = 0;
      while (b < s.size() && std::isspace(static_cast<unsigned char>(s[b])) != 0) ++b;
      s = s.substr(b);
    };
    strip(key);
    strip(value);
    std::transform(key.begin(), key.end(), key.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    keys[key] = value;
    if (key == "elementdatafile") {
      dataOffset = static_cast<std::uintmax_t>(in.tellg());
      break;
    }
  }
  if (keys.count("elementdatafile") == 0) fail(file, "MetaImage header without ElementDataFile");
  std::istringstream dims(keys["dimsize"]);
  std::uintmax_t voxels = 1;
  int axis = 0;
  for (long long d = 0; dims >> d;) {
    ++axis;
    if (d < 1) {
      fail(file, "bad MetaImage header: DimSize " + std::to_string(axis) + " is " +
                     std::to_string(d) + " (must be at least 1)");
    }
    voxels *= static_cast<std::uintmax_t>(d);
  }
  if (axis == 0) fail(file, "MetaImage header without DimSize");
  static const std::map<std::string, int> kBytes = {
      {"MET_CHAR", 1},  {"MET_UCHAR", 1},  {"MET_SHORT", 2},     {"MET_USHORT", 2},
      {"MET_INT", 4},   {"MET_UINT", 4},   {"MET_LONG", 4},      {"MET_ULONG", 4},
      {"MET_FLOAT", 4}, {"MET_DOUBLE", 8}, {"MET_LONG_LONG", 8}, {"MET_ULONG_LONG", 8}};
  const auto type = kBytes.find(keys["elementtype"]);
  if (type == kBytes.end()) return;  // ITK reports unknown element types itself
  long long channels = 1;
  if (keys.count("elementnumberofchannels") != 0) {
    channels = std::atoll(keys["elementnumberofchannels"].c_str());
  }
  const std::uintmax_t expected =
      voxels * static_cast<std::uintmax_t>(std::max(1LL, channels)) * type->second;
  std::string compressed = keys["compresseddata"];
  std::transform(compressed.begin(), compressed.end(), compressed.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  const bool zlib = compressed == "true";
  if (zlib && keys.count("compresseddatasize") == 0) {
    // MetaIO then reads zeros without a word (seen with ITK 5.2): refuse instead.
    fail(file, "compressed MetaImage data without CompressedDataSize");
  }
  const long long headerSize =
      keys.count("headersize") != 0 ? std::atoll(keys["headersize"].c_str()) : 0;
  const std::string data = keys["elementdatafile"];
  const fs::path folder = file.parent_path();

  // Data files and the bytes each must hold.
  std::vector<std::pair<fs::path, std::uintmax_t>> parts;
  std::istringstream pattern(data);
  std::string name;
  long long first = 0, last = 0, step = 1;
  const bool isPattern =
      data.find('%') != std::string::npos && static_cast<bool>(pattern >> name >> first >> last);
  if (isPattern && !(pattern >> step)) step = 1;
  if (data == "LOCAL") {
    parts.push_back({file, expected});
  } else if (data.rfind("LIST", 0) == 0) {
    return;  // file names follow on the next lines; rare, left to ITK
  } else if (isPattern && step > 0 && last >= first) {
    const auto count = static_cast<std::uintmax_t>((last - first) / step + 1);
    if (count > 100000) fail(file, "MetaImage file pattern names too many files");
    for (long long i = first; i <= last; i += step) {
      parts.push_back({folder / formatIndex(file, name, i), expected / count});
    }
  } else {
    parts.push_back({fs::path(data).is_absolute() ? fs::path(data) : folder / data, expected});
  }
  for (const auto& [part, bytes] : parts) {
    std::error_code ec;
    const std::uintmax_t size = fs::file_size(part, ec);
    if (ec) fail(file, "MetaImage data file " + part.filename().string() + " is missing");
    std::uintmax_t offset = part == file ? dataOffset : 0;
    if (headerSize > 0) offset += static_cast<std::uintmax_t>(headerSize);
    if (headerSize == -1) continue;  // data at the end of the file: no offset to check
    const std::uintmax_t available = size > offset ? size - offset : 0;
    if (zlib && parts.size() == 1) {
      const std::int64_t inflated = inflatedSize(part, offset);
      if (inflated < 0 || static_cast<std::uintmax_t>(inflated) < bytes) {
        fail(file, "truncated or corrupt compressed MetaImage data in " + part.filename().string());
      }
    } else if (!zlib && available < bytes) {
      fail(file, "truncated MetaImage data (" + part.filename().string() + " holds " +
                     std::to_string(available) + " of " + std::to_string(bytes) + " bytes)");
    }
  }
}

}  // namespace

CtVolume loadItkFile(const fs::path& file, const std::string& ext, std::uint64_t maxVoxels) {
  using Image = itk::Image<float, 3>;
  auto reader = itk::ImageFileReader<Image>::New();
  CtVolume volume;
  const bool gz = ext == ".nii.gz";
  if (ext == ".nii" || gz) {
    checkNiftiHeader(file, gz);
    reader->SetImageIO(itk::NiftiImageIO::New());
    volume.format = "NIfTI";
  } else if (ext == ".nrrd" || ext == ".nhdr") {
    reader->SetImageIO(itk::NrrdImageIO::New());
    volume.format = "NRRD";
  } else {
    checkMetaImageData(file);
    reader->SetImageIO(itk::MetaImageIO::New());
    volume.format = "MetaImage";
  }
  reader->SetFileName(file.string());
  LibraryMessages messages;
  const auto cannotRead = [&](const std::exception& e) {
    return InputError(file.string() + ": cannot read " + volume.format + " image (" +
                      itkMessage(e) + ")");
  };
  // The header first: nothing is allocated for a size the file cannot hold.
  try {
    reader->UpdateOutputInformation();
  } catch (const std::exception& e) {
    throw cannotRead(e);
  }
  const itk::ImageIOBase& io = *reader->GetImageIO();
  std::uint64_t voxels = 1;
  for (unsigned a = 0; a < io.GetNumberOfDimensions(); ++a) {
    const auto n = static_cast<std::uint64_t>(io.GetDimensions(a));
    if (n == 0) fail(file, "dimension " + std::to_string(a + 1) + " is 0");
    voxels = n > maxVoxels / voxels ? maxVoxels + 1 : voxels * n;  // no overflow
  }
  if (voxels > maxVoxels) {
    fail(file, "the header announces more than " + std::to_string(maxVoxels) +
                   " voxels (LoadOptions::maxVoxels)");
  }
  if (io.GetNumberOfComponents() != 1) fail(file, "not a scalar image");
  if (volume.format == "NIfTI") checkNiftiComplete(file, gz, io);
  try {
    reader->Update();
  } catch (const std::exception& e) {
    throw cannotRead(e);
  }
  for (const auto& m : messages.lines()) volume.notes.push_back(volume.format + " reader: " + m);
  const Image* image = reader->GetOutput();
  if (image->GetNumberOfComponentsPerPixel() != 1) fail(file, "not a scalar image");
  gridFromItk(image, volume);
  if (volume.numVoxels() == 0) fail(file, "empty image");
  if (volume.size[2] < 2) fail(file, "a single slice is not a volume");
  volume.hu.assign(image->GetBufferPointer(), image->GetBufferPointer() + volume.numVoxels());
  return volume;
}

}  // namespace tetdrill::io::detail
