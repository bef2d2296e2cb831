// SPDX-License-Identifier: AGPL-3.0-or-later
// Corrupt CT inputs that ITK/GDCM would accept silently (issue 14): each is built here, in the
// test's own folder, from a good file of ../shared/data or a phantom, and must give one clear
// InputError naming the file (or, for DICOM with skipUnreadable, a warning naming every skipped
// file and the gap it left). Every case has a positive control: the unbroken file loads.
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>

#include "phantoms.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/ct_volume.h"

namespace fs = std::filesystem;
using namespace tetdrill;

namespace {

const fs::path kCt = fs::path(TETDRILL_SHARED_DATA) / "ct";

std::string readFile(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeFile(const fs::path& file, const std::string& bytes) {
  std::ofstream(file, std::ios::binary) << bytes;
}

std::string gunzip(const fs::path& file) {
  gzFile f = gzopen(file.c_str(), "rb");
  std::string out;
  std::vector<char> buf(1 << 16);
  int n = 0;
  while ((n = gzread(f, buf.data(), static_cast<unsigned>(buf.size()))) > 0)
    out.append(buf.data(), n);
  gzclose(f);
  return out;
}

void gzipTo(const fs::path& file, const std::string& bytes) {
  gzFile f = gzopen(file.c_str(), "wb");
  gzwrite(f, bytes.data(), static_cast<unsigned>(bytes.size()));
  gzclose(f);
}

/// The load fails with an InputError whose one line names `file` and contains `fragment`.
void expectRejected(const fs::path& input, const std::string& fragment,
                    const io::LoadOptions& options = {}) {
  try {
    (void)io::loadCt(input, options);
    ADD_FAILURE() << input << " was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(fragment), std::string::npos) << what;
    EXPECT_NE(what.find(input.filename().string()), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

// The 30-slice TotalSegmentator CT, decompressed (NIfTI-1, 348-byte header + 4 bytes extension).
std::string smallNifti() {
  return gunzip(kCt / "totalsegmentator-example" / "example_ct_sm.nii.gz");
}

void setInt16(std::string& bytes, std::size_t offset, std::int16_t v) {
  std::memcpy(bytes.data() + offset, &v, 2);
}

// The 93 headsq slices concatenated: 64 x 64 x 93 little-endian int16.
std::string headsqRaw() {
  std::string raw;
  for (int k = 1; k <= 93; ++k)
    raw += readFile(kCt / "headsq-quarter" / ("quarter." + std::to_string(k)));
  return raw;
}

std::string mhdHeader(const std::string& dataFile, std::size_t compressedSize = 0) {
  std::string h =
      "ObjectType = Image\nNDims = 3\nDimSize = 64 64 93\nElementSpacing = 3.2 3.2 1.5\n"
      "ElementType = MET_SHORT\nElementByteOrderMSB = False\n";
  if (compressedSize > 0) {
    h += "CompressedData = True\nCompressedDataSize = " + std::to_string(compressedSize) + "\n";
  }
  return h + "ElementDataFile = " + dataFile + "\n";
}

}  // namespace

TEST(CorruptInputs, NiftiZeroDimensionAndBrokenMagicAreRejected) {
  const fs::path dir = test::freshDir("corrupt_nifti");
  const std::string good = smallNifti();
  ASSERT_GT(good.size(), 348u);
  writeFile(dir / "good.nii", good);
  gzipTo(dir / "good.nii.gz", good);
  EXPECT_EQ(io::loadCt(dir / "good.nii").size[2], 30u);  // positive control
  EXPECT_EQ(io::loadCt(dir / "good.nii.gz").size[0], 122u);
  for (int axis = 1; axis <= 3; ++axis) {
    std::string zero = good;
    setInt16(zero, 40 + 2 * static_cast<std::size_t>(axis), 0);
    const std::string name = "zero" + std::to_string(axis);
    writeFile(dir / (name + ".nii"), zero);
    gzipTo(dir / (name + ".nii.gz"), zero);
    expectRejected(dir / (name + ".nii"), "dimension " + std::to_string(axis) + " is 0");
    expectRejected(dir / (name + ".nii.gz"), "dimension " + std::to_string(axis) + " is 0");
  }
  std::string dim0 = good;
  setInt16(dim0, 40, 0);
  writeFile(dir / "dim0.nii", dim0);
  expectRejected(dir / "dim0.nii", "dim[0] is 0");
  std::string magic = good;
  std::memcpy(magic.data() + 344, "xx1\0", 4);
  writeFile(dir / "magic.nii", magic);
  gzipTo(dir / "magic.nii.gz", magic);
  expectRejected(dir / "magic.nii", "bad NIfTI magic");
  expectRejected(dir / "magic.nii.gz", "Analyze");
  writeFile(dir / "short.nii", good.substr(0, 200));
  expectRejected(dir / "short.nii", "truncated NIfTI header");
  std::string size = good;
  size[0] = 'x';
  writeFile(dir / "size.nii", size);
  expectRejected(dir / "size.nii", "not a NIfTI file");
}

TEST(CorruptInputs, MetaImageWithTruncatedDataIsRejected) {
  const fs::path dir = test::freshDir("corrupt_mha");
  const std::string raw = headsqRaw();
  ASSERT_EQ(raw.size(), 64u * 64 * 93 * 2);
  writeFile(dir / "full.raw", raw);
  writeFile(dir / "good.mhd", mhdHeader("full.raw"));
  writeFile(dir / "good.mha", mhdHeader("LOCAL") + raw);
  EXPECT_EQ(io::loadCt(dir / "good.mhd").size[2], 93u);  // positive controls
  EXPECT_EQ(io::loadCt(dir / "good.mha").size[2], 93u);
  writeFile(dir / "cut.raw", raw.substr(0, 300000));
  writeFile(dir / "cut.mhd", mhdHeader("cut.raw"));
  expectRejected(dir / "cut.mhd", "holds 300000 of 761856 bytes");
  writeFile(dir / "cut.mha", mhdHeader("LOCAL") + raw.substr(0, raw.size() - 1));
  expectRejected(dir / "cut.mha", "truncated MetaImage data");
  writeFile(dir / "nofile.mhd", mhdHeader("absent.raw"));
  expectRejected(dir / "nofile.mhd", "absent.raw is missing");
  writeFile(dir / "zero.mhd",
            "NDims = 3\nDimSize = 64 0 93\nElementType = MET_SHORT\n"
            "ElementDataFile = full.raw\n");
  expectRejected(dir / "zero.mhd", "DimSize 2 is 0");
  // Per-slice files (the header shipped with headsq): one slice emptied.
  const fs::path slices = dir / "slices";
  fs::create_directories(slices);
  for (int k = 1; k <= 93; ++k) {
    const std::string name = "quarter." + std::to_string(k);
    fs::copy_file(kCt / "headsq-quarter" / name, slices / name);
  }
  writeFile(slices / "list.mhd", mhdHeader("quarter.%d 1 93 1"));
  EXPECT_EQ(io::loadCt(slices / "list.mhd").size[2], 93u);
  writeFile(slices / "quarter.50", "");
  expectRejected(slices / "list.mhd", "quarter.50 holds 0 of 8192 bytes");
  writeFile(slices / "fmt.mhd", mhdHeader("quarter.%s%n 1 93 1"));
  expectRejected(slices / "fmt.mhd", "not of the form name%d");
  // zlib-compressed LOCAL data, cut short.
  std::vector<unsigned char> packed(compressBound(static_cast<uLong>(raw.size())));
  uLongf packedSize = static_cast<uLongf>(packed.size());
  ASSERT_EQ(compress(packed.data(), &packedSize, reinterpret_cast<const Bytef*>(raw.data()),
                     static_cast<uLong>(raw.size())),
            Z_OK);
  const std::string zdata(reinterpret_cast<const char*>(packed.data()), packedSize);
  writeFile(dir / "z.mha", mhdHeader("LOCAL", zdata.size()) + zdata);
  EXPECT_EQ(io::loadCt(dir / "z.mha").hu, io::loadCt(dir / "good.mha").hu);
  writeFile(dir / "zcut.mha", mhdHeader("LOCAL", zdata.size()) + zdata.substr(0, zdata.size() / 2));
  expectRejected(dir / "zcut.mha", "truncated or corrupt compressed");
  // Without CompressedDataSize ITK 5.2 reads zeros silently.
  std::string nosize = mhdHeader("LOCAL", zdata.size()) + zdata;
  nosize.erase(
      nosize.find("CompressedDataSize"),
      nosize.find('\n', nosize.find("CompressedDataSize")) - nosize.find("CompressedDataSize") + 1);
  writeFile(dir / "znosize.mha", nosize);
  expectRejected(dir / "znosize.mha", "without CompressedDataSize");
}

TEST(CorruptInputs, DicomSeriesWithAnUnreadableSliceFailsOrWarnsWithTheGap) {
  io::ImageGrid g;
  g.size = {24, 24, 12};
  g.spacing = {1.0, 1.0, 2.0};
  g.origin = {-12, -12, -12};
  const io::CtVolume ct = test::makePhantom(g, test::shell({0, 0, 0}, 4, 9));
  const fs::path good = test::freshDir("dicom_good_series");
  test::writeDicomSeries(ct, good, 1, -1024, "1.2.3.4.50");
  const io::CtVolume reference = io::loadCt(good);
  ASSERT_EQ(reference.size[2], 12u);
  EXPECT_TRUE(reference.warnings.empty());
  // Slice files are slice1000.dcm (k = 0) .. slice989.dcm (k = 11).
  struct Case {
    const char* name;
    std::string bytes;
    const char* why;
  };
  const std::string otherFormat = readFile(kCt / "headsq-quarter" / "quarter.50");
  for (const Case& c :
       {Case{"empty", "", "empty file"}, Case{"other_format", otherFormat, "not a DICOM file"}}) {
    const fs::path dir = test::freshDir(std::string("dicom_unreadable_") + c.name);
    for (const auto& e : fs::directory_iterator(good))
      fs::copy_file(e.path(), dir / e.path().filename());
    writeFile(dir / "slice995.dcm", c.bytes);  // k = 5 replaced
    expectRejected(dir, "unreadable file among the slices");
    try {
      (void)io::loadCt(dir);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("slice995.dcm"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(c.why), std::string::npos) << e.what();
    }
    io::LoadOptions skip;
    skip.skipUnreadable = true;
    const io::CtVolume v = io::loadCt(dir, skip);
    ASSERT_EQ(v.warnings.size(), 2u);
    EXPECT_NE(v.warnings[0].find("slice995.dcm"), std::string::npos) << v.warnings[0];
    // The gap: slices 4 and 6 are 4 mm apart (twice the spacing), and the grid keeps 12 slices.
    EXPECT_NE(v.warnings[1].find("gap of 4 mm between slice996.dcm and slice994.dcm"),
              std::string::npos)
        << v.warnings[1];
    EXPECT_EQ(v.size[2], 12u);
    EXPECT_NEAR(v.spacing[2], 2.0, 1e-6);
  }
  // A file that is not named like the slices is ignored without a word (a README, a DICOMDIR).
  const fs::path readme = test::freshDir("dicom_with_readme");
  for (const auto& e : fs::directory_iterator(good))
    fs::copy_file(e.path(), readme / e.path().filename());
  writeFile(readme / "README.txt", "series exported for a test\n");
  const io::CtVolume r = io::loadCt(readme);
  EXPECT_TRUE(r.warnings.empty());
  EXPECT_EQ(r.hu, reference.hu);
}
