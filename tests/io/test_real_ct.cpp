// SPDX-License-Identifier: AGPL-3.0-or-later
// Every real CT sample in ../shared/data/ct: geometry as documented in its README, a plausible
// bone fraction, and a valid tet mesh (kept cheap: coarse spacing or small surfaces).
#include <gtest/gtest.h>

#include <filesystem>

#include "tetdrill/core/error.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/segmentation.h"

namespace fs = std::filesystem;
using namespace tetdrill;

namespace {

const fs::path kCt = fs::path(TETDRILL_SHARED_DATA) / "ct";

void expectGeometry(const io::CtVolume& v, std::array<std::size_t, 3> size,
                    std::array<double, 3> spacing) {
  EXPECT_EQ(v.size, size);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(v.spacing[a], spacing[a], 1e-3) << a;
  EXPECT_EQ(v.hu.size(), v.numVoxels());
}

// Fraction of voxels in the default bone window, every component of at least 1 cm^3 kept.
double boneFraction(const io::CtVolume& v) {
  io::SegmentationParams p;
  p.minComponentVolumeMm3 = 1000.0;
  const io::LabelMap l = io::segmentBone(v, p);
  return double(l.boneVoxels) / double(l.numVoxels());
}

void expectMeshes(const io::CtVolume& v, io::SegmentationParams seg, int triangles) {
  const io::LabelMap labels = io::segmentBone(v, seg);
  io::MeshingParams p;
  p.targetTriangles = triangles;
  const io::MeshingResult r = io::meshBone(v, labels, p);
  ASSERT_GT(r.mesh.numTets(), 100u);
  for (const auto& t : r.mesh.tets) {
    ASSERT_GT(core::signedVolume(r.mesh.point(t[0]), r.mesh.point(t[1]), r.mesh.point(t[2]),
                                 r.mesh.point(t[3])),
              0.0);
  }
  // Marching-cubes surfaces kept as they are (TetGen -Y) bound the dihedral angles from below.
  EXPECT_GT(r.stats.minDihedralDeg, 0.01);
  // The mesh volume is of the order of the bone voxels' volume (blur and smoothing shrink thin
  // plates).
  const double voxels = double(labels.boneVoxels) * labels.voxelVolume();
  EXPECT_GT(r.stats.volumeMm3, 0.2 * voxels);
  EXPECT_LT(r.stats.volumeMm3, 1.3 * voxels);
  // Density: bone tets are mostly above the threshold.
  double mean = 0.0;
  for (float d : r.mesh.density) mean += d;
  EXPECT_GT(mean / double(r.mesh.numTets()), 150.0);
}

}  // namespace

TEST(RealCt, HeadsqQuarterItkHeaders) {
  io::LoadOptions o;
  o.huOffset = -1024.0;  // stored as HU + 1024
  const io::CtVolume nrrd = io::loadCt(kCt / "headsq-quarter" / "quarter_itk.nhdr", o);
  const io::CtVolume mhd = io::loadCt(kCt / "headsq-quarter" / "headsq_itk.mhd", o);
  expectGeometry(nrrd, {64, 64, 93}, {3.2, 3.2, 1.5});
  expectGeometry(mhd, {64, 64, 93}, {3.2, 3.2, 1.5});
  EXPECT_EQ(nrrd.hu, mhd.hu);
  EXPECT_NEAR(nrrd.huRange()[0], -1024.0, 1e-3);
  const double f = boneFraction(nrrd);
  EXPECT_GT(f, 0.02);
  EXPECT_LT(f, 0.15);
  expectMeshes(nrrd, {}, 12000);
}

TEST(RealCt, TotalSegmentatorNifti) {
  const io::CtVolume v = io::loadCt(kCt / "totalsegmentator-example" / "example_ct.nii.gz");
  expectGeometry(v, {122, 101, 112}, {3, 3, 3});
  EXPECT_NEAR(v.huRange()[0], -1207.0, 1.0);
  EXPECT_NEAR(v.huRange()[1], 3382.0, 1.0);
  const double f = boneFraction(v);
  EXPECT_GT(f, 0.003);
  EXPECT_LT(f, 0.15);
  const io::CtVolume small = io::loadCt(kCt / "totalsegmentator-example" / "example_ct_sm.nii.gz");
  EXPECT_EQ(small.size[2], 30u);
  expectMeshes(v, {}, 8000);
}

TEST(RealCt, TotalSegmentatorJpeg2000Dicom) {
  const io::CtVolume v = io::loadCt(kCt / "totalsegmentator-example" / "example_ct_dicom");
  expectGeometry(v, {512, 512, 20}, {0.977, 0.977, 2.0});
  EXPECT_EQ(v.modality, "CT");
  EXPECT_NEAR(v.huRange()[0], -1024.0, 1.0);
  EXPECT_NEAR(v.huRange()[1], 1839.0, 1.0);
  const double f = boneFraction(v);
  EXPECT_GT(f, 0.002);
  EXPECT_LT(f, 0.15);
  io::SegmentationParams seg;
  seg.isotropicSpacing = 1.5;
  expectMeshes(v, seg, 8000);
}

TEST(RealCt, PhilipsSkullBaseDicom) {
  const io::CtVolume v = io::loadCt(kCt / "philips-head-phantom-skullbase" / "S2030_first60");
  expectGeometry(v, {512, 512, 60}, {0.451, 0.451, 1.0});
  EXPECT_EQ(v.modality, "CT");
  EXPECT_TRUE(v.notes.empty());  // uniform, untilted
  // README: 8.9 % of voxels above 300 HU.
  std::size_t above = 0;
  for (float h : v.hu) above += h > 300.f ? 1 : 0;
  EXPECT_NEAR(double(above) / double(v.numVoxels()), 0.089, 0.005);
  // Cheap mesh: resampled to 1.5 mm inside a box around the petrous ridges.
  io::SegmentationParams seg;
  seg.isotropicSpacing = 1.5;
  expectMeshes(v, seg, 8000);
}
