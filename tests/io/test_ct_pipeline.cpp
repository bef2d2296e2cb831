// SPDX-License-Identifier: AGPL-3.0-or-later
// CT loading, segmentation and meshing on phantoms with known geometry (written here as NIfTI and
// DICOM) and on every real CT sample of ../shared/data/ct.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <thread>

#include "phantoms.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/cancel.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/io/segmentation.h"

namespace fs = std::filesystem;
using namespace tetdrill;

namespace {

const fs::path kCt = fs::path(TETDRILL_SHARED_DATA) / "ct";
constexpr double kR0 = 9.0, kR1 = 16.0;  // shell radii, mm
const double kShellVolume = 4.0 / 3.0 * std::numbers::pi * (kR1 * kR1 * kR1 - kR0 * kR0 * kR0);

io::ImageGrid shellGrid(double dz = 1.0) {
  io::ImageGrid g;
  g.size = {40, 40, static_cast<std::size_t>(std::lround(40 / dz))};
  g.spacing = {1.0, 1.0, dz};
  g.origin = {-20.0, -19.5, -20.0};
  return g;
}

/// Phantom boundary is the 0 HU level: segment at 0 HU.
io::SegmentationParams zeroHu() {
  io::SegmentationParams p;
  p.lowerHu = 0.0;
  return p;
}

io::MeshingParams quickMesh() {
  io::MeshingParams p;
  p.targetTriangles = 6000;
  return p;
}

void expectValidMesh(const core::TetMesh& mesh, double minDihedralBound) {
  ASSERT_GT(mesh.numTets(), 0u);
  for (const auto& t : mesh.tets) {
    ASSERT_GT(
        core::signedVolume(mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3])),
        0.0);
  }
  EXPECT_GT(io::minDihedralAngleDeg(mesh), minDihedralBound);
  ASSERT_EQ(mesh.density.size(), mesh.numTets());
}

}  // namespace

TEST(CtPipeline, NiftiShellPhantomMeshesToTheAnalyticVolume) {
  const fs::path dir = test::freshDir("nifti_shell");
  const io::CtVolume ct = test::makePhantom(shellGrid(), test::shell({0.3, 0.1, -0.2}, kR0, kR1));
  test::writeNifti(ct, dir / "shell.nii.gz");
  const io::CtVolume loaded = io::loadCt(dir / "shell.nii.gz");
  EXPECT_EQ(loaded.size, ct.size);
  EXPECT_EQ(loaded.format, "NIfTI");
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(loaded.origin[a], ct.origin[a], 1e-4);
  const io::LabelMap labels = io::segmentBone(loaded, zeroHu());
  EXPECT_EQ(labels.components, 1u);
  const io::MeshingResult r = io::meshBone(loaded, labels, quickMesh());
  expectValidMesh(r.mesh, 0.5);
  // The cavity is not filled (fillCavities off) and the volume is the shell's.
  EXPECT_NEAR(r.stats.volumeMm3, kShellVolume, 0.03 * kShellVolume);
  const auto m = test::moments(r.mesh);
  EXPECT_NEAR(m.centroid[0], 0.3, 0.2);
  EXPECT_NEAR(m.centroid[1], 0.1, 0.2);
  EXPECT_NEAR(m.centroid[2], -0.2, 0.2);
  // Density: mean HU inside the tets; the shell interior is 1000 HU, the surface tets less.
  double weighted = 0.0;
  for (std::size_t t = 0; t < r.mesh.numTets(); ++t) weighted += r.mesh.density[t];
  EXPECT_GT(weighted / double(r.mesh.numTets()), 500.0);
  EXPECT_LE(*std::max_element(r.mesh.density.begin(), r.mesh.density.end()), 1000.0f);
  // Filling the cavity gives the full ball.
  io::SegmentationParams fill = zeroHu();
  fill.fillCavities = true;
  const io::LabelMap filled = io::segmentBone(loaded, fill);
  EXPECT_GT(filled.boneVoxels, labels.boneVoxels + 2500);
}

TEST(CtPipeline, TranslatedRotatedPhantomGivesTheTransformedMesh) {
  const fs::path dir = test::freshDir("rotated");
  // An off-centre ellipsoid: asymmetric enough that a wrong direction matrix shows.
  io::ImageGrid g = shellGrid();
  const auto ellipsoid = [](const core::Vec3& p) {
    const double x = (p[0] - 3) / 15, y = (p[1] + 2) / 10, z = (p[2] - 1) / 7;
    return x * x + y * y + z * z <= 1.0;
  };
  io::CtVolume a = test::makePhantom(g, ellipsoid);
  io::CtVolume b = a;  // same voxels, different placement in the patient frame
  const double c = std::cos(0.5), s = std::sin(0.5);  // rotation about (0,0,1) then (1,0,0)
  const double c2 = std::cos(0.3), s2 = std::sin(0.3);
  // R = Rx(0.3) * Rz(0.5), row-major
  const std::array<double, 9> rz{c, -s, 0, s, c, 0, 0, 0, 1};
  const std::array<double, 9> rx{1, 0, 0, 0, c2, -s2, 0, s2, c2};
  std::array<double, 9> rot{};
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k)
      for (int m = 0; m < 3; ++m) rot[3 * r + k] += rx[3 * r + m] * rz[3 * m + k];
  b.direction = rot;
  b.origin = {100.0, -50.0, 25.0};
  test::writeNifti(a, dir / "a.nii");
  test::writeNifti(b, dir / "b.nii");
  const io::CtVolume la = io::loadCt(dir / "a.nii"), lb = io::loadCt(dir / "b.nii");
  for (int k = 0; k < 9; ++k) EXPECT_NEAR(lb.direction[k], rot[k], 1e-5);
  const auto ma = test::moments(io::meshBone(la, io::segmentBone(la, zeroHu()), quickMesh()).mesh);
  const auto mb = test::moments(io::meshBone(lb, io::segmentBone(lb, zeroHu()), quickMesh()).mesh);
  EXPECT_NEAR(ma.volume, 4.0 / 3.0 * std::numbers::pi * 15 * 10 * 7, 0.03 * ma.volume);
  EXPECT_NEAR(mb.volume, ma.volume, 0.005 * ma.volume);
  // Expected centroid of b: R (ca - oa) + ob.
  for (int r = 0; r < 3; ++r) {
    double expected = b.origin[r];
    for (int k = 0; k < 3; ++k) expected += rot[3 * r + k] * (ma.centroid[k] - a.origin[k]);
    EXPECT_NEAR(mb.centroid[r], expected, 0.05) << r;
  }
  // Covariance: R Ca R^T.
  for (int r = 0; r < 3; ++r) {
    for (int q = 0; q < 3; ++q) {
      double expected = 0.0;
      for (int k = 0; k < 3; ++k)
        for (int m = 0; m < 3; ++m)
          expected += rot[3 * r + k] * ma.covariance[3 * k + m] * rot[3 * q + m];
      EXPECT_NEAR(mb.covariance[3 * r + q], expected, 0.5) << r << "," << q;
    }
  }
}

TEST(CtPipeline, DicomSeriesHonoursSlopeInterceptAndMeshes) {
  const fs::path dir = test::freshDir("dicom_shell");
  const io::ImageGrid g = shellGrid(1.5);
  const io::CtVolume ct = test::makePhantom(g, test::shell({0, 0, 0}, kR0, kR1));
  test::writeDicomSeries(ct, dir, 2.0, -1024.0, "1.2.826.0.1.3680043.2.1125.7.1");
  const io::CtVolume loaded = io::loadCt(dir);
  EXPECT_EQ(loaded.format, "DICOM");
  EXPECT_EQ(loaded.modality, "CT");
  EXPECT_EQ(loaded.seriesDescription, "PHANTOM SHELL");
  ASSERT_EQ(loaded.size, ct.size);
  EXPECT_NEAR(loaded.spacing[2], 1.5, 1e-6);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(loaded.origin[a], ct.origin[a], 1e-4);
  // HU = stored * slope + intercept, stored = round((HU + 1024) / 2): error at most 1 HU.
  double maxError = 0.0;
  for (std::size_t v = 0; v < ct.hu.size(); ++v) {
    maxError = std::max(maxError, double(std::abs(loaded.hu[v] - ct.hu[v])));
  }
  EXPECT_LE(maxError, 1.0 + 1e-3);
  const auto range = loaded.huRange();
  EXPECT_NEAR(range[0], -1000.0, 1.0);
  EXPECT_NEAR(range[1], 1000.0, 1.0);
  const io::MeshingResult r = io::meshBone(loaded, io::segmentBone(loaded, zeroHu()), quickMesh());
  expectValidMesh(r.mesh, 0.5);
  EXPECT_NEAR(r.stats.volumeMm3, kShellVolume, 0.03 * kShellVolume);
  // --hu-offset shifts every voxel.
  io::LoadOptions shifted;
  shifted.huOffset = 24.0;
  EXPECT_NEAR(io::loadCt(dir, shifted).huRange()[0], range[0] + 24.0, 1e-3);
}

TEST(CtPipeline, UnevenSliceGapsAreResampledAndGiveTheSameMesh) {
  const fs::path even = test::freshDir("dicom_even"), uneven = test::freshDir("dicom_uneven");
  const io::ImageGrid g = shellGrid(1.0);
  const auto inside = test::shell({0, 0, 0}, kR0, kR1);
  const io::CtVolume ct = test::makePhantom(g, inside);
  test::writeDicomSeries(ct, even, 1.0, -1024.0, "1.2.826.0.1.3680043.2.1125.7.2");
  // Gaps of 1 mm with two missing slices (gaps of 2 and 3 mm) and a 1.5 mm gap.
  std::vector<double> z;
  for (int k = 0; k < 40; ++k) {
    if (k == 10 || k == 25 || k == 26) continue;
    z.push_back(k == 33 ? 33.5 : double(k));
  }
  test::writeDicomSeries(ct, uneven, 1.0, -1024.0, "1.2.826.0.1.3680043.2.1125.7.3", z, inside);
  const io::CtVolume a = io::loadCt(even), b = io::loadCt(uneven);
  EXPECT_TRUE(a.notes.empty());
  ASSERT_EQ(b.notes.size(), 1u);
  EXPECT_NE(b.notes[0].find("largest gap 3 mm"), std::string::npos) << b.notes[0];
  EXPECT_NEAR(b.spacing[2], 1.0, 1e-9);
  EXPECT_EQ(b.size[2], a.size[2]);
  const auto ma = test::moments(io::meshBone(a, io::segmentBone(a, zeroHu()), quickMesh()).mesh);
  const auto mb = test::moments(io::meshBone(b, io::segmentBone(b, zeroHu()), quickMesh()).mesh);
  EXPECT_NEAR(mb.volume, ma.volume, 0.03 * ma.volume);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(mb.centroid[k], ma.centroid[k], 0.3);
}

TEST(CtPipeline, BadDicomFoldersAreRejectedWithAMessage) {
  const io::ImageGrid g = shellGrid(2.0);
  const io::CtVolume ct = test::makePhantom(g, test::shell({0, 0, 0}, kR0, kR1));
  const auto expectInputError = [](const fs::path& input, const std::string& fragment) {
    try {
      (void)io::loadCt(input);
      ADD_FAILURE() << input << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
    }
  };
  expectInputError(test::freshDir("dicom_empty"), "empty folder");
  {
    const fs::path dir = test::freshDir("dicom_junk");
    std::ofstream(dir / "a.dcm") << "not a dicom file";
    expectInputError(dir, "no DICOM files");
  }
  {
    const fs::path dir = test::freshDir("dicom_single");
    test::writeDicomSeries(ct, dir, 1, -1024, "1.2.3.4.1", {0.0}, test::shell({0, 0, 0}, kR0, kR1));
    expectInputError(dir, "single slice");
  }
  {
    // Two series: the larger is taken and the choice is reported; --series picks the other.
    const fs::path dir = test::freshDir("dicom_two");
    test::writeDicomSeries(ct, dir / ".." / "dicom_two", 1, -1024, "1.2.3.4.2");
    const fs::path tmp = test::freshDir("dicom_two_b");
    test::writeDicomSeries(ct, tmp, 1, -1024, "1.2.3.4.3", {0.0, 2.0, 4.0},
                           test::shell({0, 0, 0}, kR0, kR1));
    for (const auto& e : fs::directory_iterator(tmp))
      fs::copy_file(e.path(), dir / ("b" + e.path().filename().string()));
    const io::CtVolume v = io::loadCt(dir);
    EXPECT_EQ(v.seriesUid, "1.2.3.4.2");
    ASSERT_FALSE(v.notes.empty());
    EXPECT_NE(v.notes[0].find("2 series"), std::string::npos);
    io::LoadOptions pick;
    pick.seriesUid = "1.2.3.4.3";
    EXPECT_EQ(io::loadCt(dir, pick).size[2], 3u);
    pick.seriesUid = "9.9";
    EXPECT_THROW((void)io::loadCt(dir, pick), InputError);
  }
  {
    // A slice with another orientation.
    const fs::path dir = test::freshDir("dicom_mixed_orientation");
    test::writeDicomSeries(ct, dir, 1, -1024, "1.2.3.4.4");
    io::CtVolume tilted = ct;
    tilted.direction = {1, 0, 0, 0, 0.8, -0.6, 0, 0.6, 0.8};
    const fs::path other = test::freshDir("dicom_mixed_orientation_b");
    test::writeDicomSeries(tilted, other, 1, -1024, "1.2.3.4.4", {100.0},
                           test::shell({0, 0, 0}, kR0, kR1));
    fs::copy_file(fs::directory_iterator(other)->path(), dir / "odd.dcm");
    expectInputError(dir, "mixed orientations");
  }
  {
    // A slice of another size.
    const fs::path dir = test::freshDir("dicom_mixed_size");
    test::writeDicomSeries(ct, dir, 1, -1024, "1.2.3.4.5");
    io::CtVolume small = ct;
    small.size = {20, 20, ct.size[2]};
    small.hu.assign(small.numVoxels(), 0.f);
    const fs::path other = test::freshDir("dicom_mixed_size_b");
    test::writeDicomSeries(small, other, 1, -1024, "1.2.3.4.5", {100.0},
                           test::shell({0, 0, 0}, kR0, kR1));
    fs::copy_file(fs::directory_iterator(other)->path(), dir / "odd.dcm");
    expectInputError(dir, "mixed sizes");
  }
  {
    // A truncated slice: its pixel data cannot be decoded.
    const fs::path dir = test::freshDir("dicom_truncated");
    test::writeDicomSeries(ct, dir, 1, -1024, "1.2.3.4.6");
    const fs::path victim = fs::directory_iterator(dir)->path();
    fs::resize_file(victim, fs::file_size(victim) / 2);
    expectInputError(dir, "cannot decode");
  }
}

TEST(CtPipeline, BadFilesAndThresholdsAreRejected) {
  const fs::path dir = test::freshDir("bad_files");
  const io::CtVolume ct = test::makePhantom(shellGrid(2.0), test::shell({0, 0, 0}, kR0, kR1));
  test::writeNifti(ct, dir / "ok.nii.gz");
  test::writeNifti(ct, dir / "ok.nii");
  fs::copy_file(dir / "ok.nii.gz", dir / "cut.nii.gz");
  fs::resize_file(dir / "cut.nii.gz", fs::file_size(dir / "ok.nii.gz") / 2);
  fs::copy_file(dir / "ok.nii", dir / "cut.nii");
  fs::resize_file(dir / "cut.nii", fs::file_size(dir / "ok.nii") / 2);
  std::ofstream(dir / "junk.nii") << std::string(400, 'x');
  std::ofstream(dir / "empty.nrrd");
  for (const char* name :
       {"cut.nii.gz", "cut.nii", "junk.nii", "empty.nrrd", "missing.mha", "x.png"}) {
    try {
      (void)io::loadCt(dir / name);
      ADD_FAILURE() << name << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  // Upstream headsq header: "spacings" with "space", which ITK rejects.
  EXPECT_THROW((void)io::loadCt(kCt / "headsq-quarter" / "quarter.nhdr"), InputError);
  io::SegmentationParams nothing;
  nothing.lowerHu = 2000;
  try {
    (void)io::segmentBone(ct, nothing);
    ADD_FAILURE() << "empty selection accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("selects no voxel"), std::string::npos) << e.what();
  }
  io::SegmentationParams outside;
  outside.roiMm = io::Box{{500, 500, 500}, {600, 600, 600}};
  EXPECT_THROW((void)io::segmentBone(ct, outside), InputError);
}

TEST(CtPipeline, RoiResamplingClosingAndLabelMapFiles) {
  const fs::path dir = test::freshDir("labels");
  const io::CtVolume ct = test::makePhantom(shellGrid(), test::shell({0, 0, 0}, kR0, kR1));
  io::SegmentationParams p = zeroHu();
  p.roiMm = io::Box{{0, -30, -30}, {30, 30, 30}};  // the half shell x >= 0
  const io::LabelMap half = io::segmentBone(ct, p);
  const io::LabelMap full = io::segmentBone(ct, zeroHu());
  EXPECT_NEAR(double(half.boneVoxels), 0.5 * double(full.boneVoxels),
              0.05 * double(full.boneVoxels));
  EXPECT_GE(half.origin[0], -1e-9);
  io::SegmentationParams vox = zeroHu();
  vox.roiVoxels = io::Box{{0, 0, 0}, {19, 39, 39}};
  EXPECT_EQ(io::segmentBone(ct, vox).size[0], 20u);
  io::SegmentationParams iso = zeroHu();
  iso.isotropicSpacing = 2.0;
  const io::LabelMap coarse = io::segmentBone(ct, iso);
  EXPECT_EQ(coarse.size[0], 20u);
  EXPECT_NEAR(double(coarse.boneVoxels) * 8.0, double(full.boneVoxels),
              0.06 * double(full.boneVoxels));
  io::SegmentationParams closing = zeroHu();
  closing.closingRadiusMm = 1.5;
  EXPECT_GE(io::segmentBone(ct, closing).boneVoxels, full.boneVoxels);
  // Label maps round-trip through NRRD and NIfTI with the CT's geometry.
  io::writeLabelMap(half, dir / "half.nrrd");
  io::writeLabelMap(half, dir / "half.nii.gz");
  for (const char* name : {"half.nrrd", "half.nii.gz"}) {
    const io::CtVolume back = io::loadCt(dir / name);
    EXPECT_TRUE(back.sameGeometry(half)) << name;
    std::size_t ones = 0;
    for (float v : back.hu) ones += v == 1.f ? 1 : 0;
    EXPECT_EQ(ones, half.boneVoxels) << name;
  }
  EXPECT_THROW(io::writeLabelMap(half, dir / "half.png"), InputError);
  EXPECT_THROW(io::writeLabelMap(half, dir / "nofolder" / "half.nrrd"), InputError);
}

TEST(CtPipeline, DensityMatchesABruteForceOracle) {
  io::ImageGrid g;
  g.size = {12, 10, 9};
  g.spacing = {0.7, 0.9, 1.3};
  g.origin = {-3, -4, -5};
  g.direction = {0.8, -0.6, 0, 0.6, 0.8, 0, 0, 0, 1};
  io::CtVolume ct;
  static_cast<io::ImageGrid&>(ct) = g;
  ct.hu.resize(ct.numVoxels());
  for (std::size_t v = 0; v < ct.hu.size(); ++v) ct.hu[v] = float((v * 7919) % 1000);
  core::TetMesh mesh;
  mesh.points = {-1,  -1,  -1,  3,    -1,  -2,  0,   3,    -1,  0,   0,   3,
                 0.1, 0.1, 0.1, 0.15, 0.1, 0.1, 0.1, 0.15, 0.1, 0.1, 0.1, 0.15};
  mesh.tets = {{0, 1, 2, 3}, {4, 5, 6, 7}};
  core::validateAndOrient(mesh, "oracle");
  io::assignDensity(mesh, ct);
  // Oracle: every voxel centre, physical-space same-side tests.
  const auto inside = [&](const std::array<std::uint32_t, 4>& t, const core::Vec3& p) {
    const double v =
        core::signedVolume(mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3]));
    for (int f = 0; f < 4; ++f) {
      std::array<core::Vec3, 4> q{mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]),
                                  mesh.point(t[3])};
      q[f] = p;
      if (core::signedVolume(q[0], q[1], q[2], q[3]) * v < -1e-12) return false;
    }
    return true;
  };
  double sum = 0;
  int count = 0;
  for (std::size_t k = 0; k < g.size[2]; ++k)
    for (std::size_t j = 0; j < g.size[1]; ++j)
      for (std::size_t i = 0; i < g.size[0]; ++i)
        if (inside(mesh.tets[0], g.toPhysical({double(i), double(j), double(k)}))) {
          sum += ct.hu[ct.index(i, j, k)];
          ++count;
        }
  ASSERT_GT(count, 5);
  EXPECT_NEAR(mesh.density[0], sum / count, 1e-2);
  // The tiny tet holds no voxel centre: trilinear HU at its centroid.
  const core::Vec3 c{0.1125, 0.1125, 0.1125};
  EXPECT_NEAR(mesh.density[1], ct.sampleIndex(ct.toIndex(c)), 1e-3);
}

TEST(CtPipeline, MeshingIsCancellable) {
  const io::CtVolume ct = test::makePhantom(shellGrid(2.0), test::shell({0, 0, 0}, kR0, kR1));
  std::atomic<bool> cancel{true};
  EXPECT_THROW((void)io::segmentBone(ct, zeroHu(), &cancel), io::Cancelled);
  cancel = false;
  const io::LabelMap labels = io::segmentBone(ct, zeroHu(), &cancel);
  std::vector<std::string> stages;
  EXPECT_THROW((void)io::meshBone(
                   ct, labels, quickMesh(),
                   [&](std::string_view stage, double) {
                     stages.emplace_back(stage);
                     if (stage == "tetgen") cancel = true;
                   },
                   &cancel),
               io::Cancelled);
  EXPECT_EQ(stages.back(), "tetgen");
}

TEST(CtPipeline, ConcurrentMeshingOnWorkerThreadsIsReentrant) {
  // The GUI meshes on a worker thread: two concurrent runs give the sequential result.
#if defined(__SANITIZE_ADDRESS__)
  // TetGen runs in a fork()ed child; ASan's allocator is not fork-safe while another thread
  // allocates, so the child can deadlock under ASan (glibc's malloc is fork-safe: the normal
  // build runs this test).
  GTEST_SKIP() << "fork() from several threads is not supported under AddressSanitizer";
#endif
  const io::CtVolume ct = test::makePhantom(shellGrid(2.0), test::shell({0, 0, 0}, kR0, kR1));
  const io::LabelMap labels = io::segmentBone(ct, zeroHu());
  const io::MeshingResult reference = io::meshBone(ct, labels, quickMesh());
  std::vector<io::MeshingResult> results(2);
  std::vector<std::thread> threads;
  for (auto& r : results) {
    threads.emplace_back([&] { r = io::meshBone(ct, io::segmentBone(ct, zeroHu()), quickMesh()); });
  }
  for (auto& t : threads) t.join();
  for (const auto& r : results) {
    EXPECT_EQ(r.mesh.tets, reference.mesh.tets);
    EXPECT_EQ(r.mesh.points, reference.mesh.points);
    EXPECT_EQ(r.mesh.density, reference.mesh.density);
  }
}

TEST(CtPipeline, FemurSurfaceTetrahedralizes) {
  const core::SurfaceMesh femur = io::readSurface(fs::path(TETDRILL_SHARED_DATA) / "meshes" /
                                                  "tetgentests" / "cgal" / "femur.off");
  EXPECT_EQ(io::checkClosedManifold(femur), "");
  core::TetMesh mesh = io::tetrahedralizeSurface(femur, io::TetGenParams{}, "femur.off");
  mesh.density.assign(mesh.numTets(), 1000.f);
  expectValidMesh(mesh, 0.01);
  // -Y keeps the surface: the tet volume equals the volume the surface encloses.
  double enclosed = 0.0;
  for (const auto& t : femur.triangles) {
    const core::Vec3 o{0, 0, 0};
    enclosed += core::signedVolume(
        o, {femur.points[3 * t[0]], femur.points[3 * t[0] + 1], femur.points[3 * t[0] + 2]},
        {femur.points[3 * t[1]], femur.points[3 * t[1] + 1], femur.points[3 * t[1] + 2]},
        {femur.points[3 * t[2]], femur.points[3 * t[2] + 1], femur.points[3 * t[2] + 2]});
  }
  EXPECT_NEAR(core::totalVolume(mesh), std::abs(enclosed), 1e-9 * std::abs(enclosed) + 1e-12);
  EXPECT_EQ(io::boundarySurface(mesh).triangles.size(), femur.triangles.size());
}

TEST(CtPipeline, SelfIntersectingSurfaceIsRejected) {
  // Two interpenetrating closed tetrahedra surfaces.
  core::SurfaceMesh s;
  s.points = {0, 0, 0, 4, 0, 0, 0, 4, 0, 0, 0, 4, 1, 1, 1, 5, 1, 1, 1, 5, 1, 1, 1, 5};
  for (std::uint32_t o : {0u, 4u}) {
    s.triangles.push_back({o + 0, o + 2, o + 1});
    s.triangles.push_back({o + 0, o + 1, o + 3});
    s.triangles.push_back({o + 0, o + 3, o + 2});
    s.triangles.push_back({o + 1, o + 2, o + 3});
  }
  EXPECT_EQ(io::checkClosedManifold(s), "");  // closed and manifold, but it intersects itself
  try {
    (void)io::tetrahedralizeSurface(s, io::TetGenParams{}, "two tets");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two tets"), std::string::npos) << e.what();
  }
  core::SurfaceMesh open = s;
  open.triangles.resize(7);
  EXPECT_NE(io::checkClosedManifold(open).find("hole"), std::string::npos);
}
