// SPDX-License-Identifier: AGPL-3.0-or-later
// Label maps, label tables, resampling into the CT frame and the structures' distance fields:
// the temporal-bone phantom (known geometry), brute-force distances to the structure's voxels,
// every table format, bad input, and the real TotalSegmentator CT with its segmentation.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "phantoms.h"
#include "structure_phantom.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/label_map.h"
#include "tetdrill/io/structures.h"

namespace fs = std::filesystem;

namespace tetdrill::test {
namespace {

using io::LabelVolume;

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no InputError)";
}

fs::path writeText(const fs::path& file, const std::string& text) {
  std::ofstream(file, std::ios::binary) << text;
  return file;
}

const TemporalBonePhantom& phantom() {
  static const TemporalBonePhantom p = makeTemporalBonePhantom();
  return p;
}

TEST(LabelMap, SlicerSegNrrdGivesNamesColoursAndLabels) {
  const fs::path dir = freshDir("seg_nrrd");
  writeSegNrrd(phantom().labels, dir / "phantom.seg.nrrd");
  const LabelVolume v = io::loadLabelVolume(dir / "phantom.seg.nrrd");
  EXPECT_EQ(v.format, "Slicer segmentation");
  EXPECT_TRUE(v.sameGeometry(phantom().labels));
  ASSERT_EQ(v.segments.size(), 2u);
  EXPECT_EQ(v.segments[0].name, "facial_nerve");
  EXPECT_EQ(v.segments[0].label, 1);
  EXPECT_EQ(v.segments[1].name, "sigmoid_sinus");
  EXPECT_EQ(v.segments[1].rgb, (std::array<std::uint8_t, 3>{0, 80, 230}));
  EXPECT_TRUE(v.segments[1].hasColour);
  EXPECT_EQ(v.count(1), phantom().labels.count(1));
  EXPECT_EQ(v.count(2), phantom().labels.count(2));
  EXPECT_GT(v.count(1), 400u);  // pi * 1 mm^2 * 19 mm / 0.125 mm^3
  const auto specs = io::chooseStructures(v, nullptr, {}, {});
  ASSERT_EQ(specs.size(), 2u);
  EXPECT_EQ(specs[0].segment.name, "facial_nerve");
}

TEST(LabelMap, NiftiAndMetaImageReadTheSameLabels) {
  const fs::path dir = freshDir("label_formats");
  for (const char* name : {"labels.nii.gz", "labels.mha", "labels.nrrd"}) {
    writeLabelImage(phantom().labels, dir / name);
    const LabelVolume v = io::loadLabelVolume(dir / name);
    EXPECT_TRUE(v.sameGeometry(phantom().labels)) << name;
    EXPECT_EQ(v.layers[0], phantom().labels.layers[0]) << name;
    EXPECT_TRUE(v.segments.empty()) << name;
  }
}

TEST(LabelMap, CorruptSegmentationHeadersAreOneLine) {
  const fs::path dir = freshDir("seg_corrupt");
  LabelVolume l = phantom().labels;
  writeSegNrrd(l, dir / "badvalue.seg.nrrd", {"Segment2_Name:=x", "Segment2_LabelValue:=abc"});
  EXPECT_NE(errorOf([&] {
              io::loadLabelVolume(dir / "badvalue.seg.nrrd");
            }).find("Segment2_LabelValue 'abc' is not a label"),
            std::string::npos);
  writeSegNrrd(l, dir / "gap.seg.nrrd", {"Segment5_Name:=x"});
  EXPECT_NE(errorOf([&] { io::loadLabelVolume(dir / "gap.seg.nrrd"); }).find("Segment2 missing"),
            std::string::npos);
  writeSegNrrd(l, dir / "layer.seg.nrrd", {"Segment2_Name:=x", "Segment2_Layer:=3"});
  EXPECT_NE(errorOf([&] { io::loadLabelVolume(dir / "layer.seg.nrrd"); }).find("1 layer(s)"),
            std::string::npos);
  writeSegNrrd(l, dir / "colour.seg.nrrd",
               {"Segment2_Name:=x", "Segment2_LabelValue:=3", "Segment2_Color:=1 2"});
  EXPECT_NE(errorOf([&] { io::loadLabelVolume(dir / "colour.seg.nrrd"); }).find("_Color"),
            std::string::npos);
  writeSegNrrd(l, dir / "nosegments.seg.nrrd", {}, false);
  EXPECT_NE(errorOf([&] {
              io::loadLabelVolume(dir / "nosegments.seg.nrrd");
            }).find("corrupt segmentation header"),
            std::string::npos);
  // A broken NRRD header (ITK's reader refuses it).
  writeText(dir / "broken.seg.nrrd", "NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: 4 4\n\n");
  const std::string e = errorOf([&] { io::loadLabelVolume(dir / "broken.seg.nrrd"); });
  EXPECT_NE(e.find("broken.seg.nrrd: cannot read label map"), std::string::npos) << e;
  EXPECT_EQ(e.find('\n'), std::string::npos);
  // Non-integer voxels.
  io::CtVolume ct = phantom().ct;
  writeNifti(ct, dir / "ct.nii");
  EXPECT_NE(errorOf([&] { io::loadLabelVolume(dir / "ct.nii"); }).find("not a label"),
            std::string::npos);
}

TEST(LabelTable, EveryFormat) {
  const fs::path dir = freshDir("label_tables");
  const auto check = [](const io::LabelTable& t, bool colour) {
    ASSERT_EQ(t.entries.size(), 2u);
    EXPECT_EQ(t.entries.at(1).name, "facial nerve");
    EXPECT_EQ(t.entries.at(7).name, "sinus");
    if (colour) {
      EXPECT_EQ(t.entries.at(7).rgb, (std::array<std::uint8_t, 3>{10, 20, 30}));
      EXPECT_TRUE(t.entries.at(7).hasColour);
    }
  };
  check(io::readLabelTable(
            writeText(dir / "a.json",
                      R"({"1": "facial nerve", "7": {"name": "sinus", "color": [10, 20, 30]}})")),
        true);
  check(
      io::readLabelTable(writeText(
          dir / "b.json",
          R"([{"label": 1, "name": "facial nerve"}, {"label": 7, "name": "sinus", "color": [10, 20, 30]}])")),
      true);
  check(io::readLabelTable(writeText(dir / "itksnap.txt",
                                     "################################################\n"
                                     "# ITK-SnAP Label Description File\n"
                                     "# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n"
                                     "    1   255    0    0        1  1  1    \"facial nerve\"\n"
                                     "    7    10   20   30        1  1  1    \"sinus\"\n")),
        true);
  const auto slicer = io::readLabelTable(
      writeText(dir / "slicer.ctbl",
                "# Color table file slicer.ctbl\n# 2 values\n1 facial_nerve 255 0 0 255\n"
                "7 sinus 10 20 30 255\n"));
  EXPECT_EQ(slicer.entries.at(1).name, "facial_nerve");
  EXPECT_EQ(slicer.entries.at(7).rgb, (std::array<std::uint8_t, 3>{10, 20, 30}));
  check(io::readLabelTable(writeText(dir / "t.tsv", "label\tname\n1\tfacial nerve\n7\tsinus\n")),
        false);
  // The shipped TotalSegmentator table.
  const auto total = io::readLabelTable(fs::path(TETDRILL_SOURCE_DIR) /
                                        "data/structures/totalsegmentator-total-v2.tsv");
  EXPECT_EQ(total.entries.size(), 117u);
  EXPECT_EQ(total.entries.at(79).name, "spinal_cord");
  EXPECT_EQ(total.entries.at(32).name, "vertebrae_T12");
  // Bad tables.
  EXPECT_NE(errorOf([&] {
              io::readLabelTable(writeText(dir / "dup.tsv", "1 a\n1 b\n"));
            }).find("dup.tsv:2: label 1 given twice"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              io::readLabelTable(writeText(dir / "bad.json", "{\"x\": 1}"));
            }).find("is not a label"),
            std::string::npos);
  EXPECT_NE(errorOf([&] {
              io::readLabelTable(writeText(dir / "bad.txt", "1 a\nfoo bar\n"));
            }).find("bad.txt:2"),
            std::string::npos);
}

TEST(LabelTable, ChoicesNamesAndErrors) {
  LabelVolume v = phantom().labels;
  v.segments.clear();
  v.file = "phantom.nii";
  io::LabelTable t;
  t.file = "table.tsv";
  t.entries[1] = {1, 0, "nerve_from_table", {1, 2, 3}, true};
  // Every label present needs a name.
  EXPECT_NE(errorOf([&] {
              io::chooseStructures(v, &t, {}, {});
            }).find("phantom.nii: label values not in the table: 2 (table table.tsv)"),
            std::string::npos);
  const auto specs = io::chooseStructures(
      v, &t, {io::parseStructureChoice("2=sinus"), io::parseStructureChoice("1")}, {});
  ASSERT_EQ(specs.size(), 2u);
  EXPECT_EQ(specs[0].segment.name, "sinus");
  EXPECT_EQ(specs[1].segment.name, "nerve_from_table");
  EXPECT_EQ(specs[1].segment.rgb, (std::array<std::uint8_t, 3>{1, 2, 3}));
  EXPECT_NE(errorOf([&] {
              io::chooseStructures(v, &t, {io::parseStructureChoice("5=x")}, {});
            }).find("empty structure 'x' (label 5 has no voxel"),
            std::string::npos);
  EXPECT_NE(errorOf([] { io::parseStructureChoice("abc"); }).find("--structure"),
            std::string::npos);
  EXPECT_NE(errorOf([] { io::parseStructureChoice("3="); }).find("empty name"), std::string::npos);
  const auto bone = io::chooseStructures(v, &t, {io::parseStructureChoice("1")}, {2});
  ASSERT_EQ(bone.size(), 2u);
  EXPECT_TRUE(bone[1].bone);
}

// Label of the source voxel whose centre is physically nearest p (brute force over all voxels).
std::int32_t nearestLabel(const LabelVolume& src, const core::Vec3& p) {
  double best = 1e300;
  std::int32_t label = -1;
  for (std::size_t k = 0; k < src.size[2]; ++k)
    for (std::size_t j = 0; j < src.size[1]; ++j)
      for (std::size_t i = 0; i < src.size[0]; ++i) {
        const core::Vec3 q = src.toPhysical({double(i), double(j), double(k)});
        const double d = std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]);
        if (d < best) {
          best = d;
          label = src.layers[0][src.index(i, j, k)];
        }
      }
  return label;
}

TEST(Resample, CoarserShiftedMapTakesTheNearestLabel) {
  // The phantom's labels on a 1 mm grid shifted by 0.3 mm, then back onto the CT's 0.5 mm grid.
  const LabelVolume& fine = phantom().labels;
  LabelVolume coarse;
  coarse.size = {31, 26, 26};
  coarse.spacing = {1.0, 1.0, 1.0};
  coarse.origin = {0.3, -0.3, 0.3};
  coarse.file = "coarse.nii";
  coarse.layers.assign(1, std::vector<std::int32_t>(coarse.numVoxels()));
  for (std::size_t k = 0; k < coarse.size[2]; ++k)
    for (std::size_t j = 0; j < coarse.size[1]; ++j)
      for (std::size_t i = 0; i < coarse.size[0]; ++i) {
        const core::Vec3 p = coarse.toPhysical({double(i), double(j), double(k)});
        // The fine voxel nearest p (unambiguous: coarse centres sit 0.1 mm off fine centres).
        const core::Vec3 f = fine.toIndex(p);
        std::size_t n[3];
        bool in = true;
        for (int a = 0; a < 3; ++a) {
          const long r = std::lround(f[a]);
          in = in && r >= 0 && r < static_cast<long>(fine.size[a]);
          n[a] = static_cast<std::size_t>(std::max(0L, r));
        }
        coarse.layers[0][coarse.index(i, j, k)] =
            in ? fine.layers[0][fine.index(n[0], n[1], n[2])] : 0;
      }
  const LabelVolume back = io::resampleLabels(coarse, phantom().ct);
  ASSERT_TRUE(back.sameGeometry(phantom().ct));
  ASSERT_FALSE(back.notes.empty());
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::size_t> pick(0, back.numVoxels() - 1);
  int checked = 0;
  for (int t = 0; t < 400; ++t) {
    const std::size_t v = pick(rng);
    const std::size_t i = v % back.size[0], j = (v / back.size[0]) % back.size[1],
                      k = v / (back.size[0] * back.size[1]);
    const core::Vec3 p = back.toPhysical({double(i), double(j), double(k)});
    const core::Vec3 q = coarse.toIndex(p);
    bool inside = true;
    for (int a = 0; a < 3; ++a) inside = inside && q[a] > -0.5 && q[a] < coarse.size[a] - 0.5;
    if (!inside) {
      EXPECT_EQ(back.layers[0][v], 0);
      continue;
    }
    // Skip ties (exactly between two coarse centres).
    bool tie = false;
    for (int a = 0; a < 3; ++a) tie = tie || std::abs(q[a] - std::floor(q[a]) - 0.5) < 1e-6;
    if (tie) continue;
    EXPECT_EQ(back.layers[0][v], nearestLabel(coarse, p)) << i << "," << j << "," << k;
    ++checked;
  }
  EXPECT_GT(checked, 300);
}

TEST(Resample, FlippedAxisIsTheSameLattice) {
  const LabelVolume& a = phantom().labels;
  LabelVolume f = a;
  f.file = "flipped.nii";
  f.origin = a.toPhysical({0, double(a.size[1] - 1), 0});
  for (int r = 0; r < 3; ++r) f.direction[3 * r + 1] = -a.direction[3 * r + 1];
  for (std::size_t k = 0; k < a.size[2]; ++k)
    for (std::size_t j = 0; j < a.size[1]; ++j)
      for (std::size_t i = 0; i < a.size[0]; ++i) {
        f.layers[0][f.index(i, a.size[1] - 1 - j, k)] = a.layers[0][a.index(i, j, k)];
      }
  const LabelVolume back = io::resampleLabels(f, phantom().ct);
  EXPECT_EQ(back.layers[0], a.layers[0]);
  EXPECT_TRUE(back.notes.empty());
}

TEST(Resample, FramesThatDisagreeOrDoNotOverlapAreOneLine) {
  LabelVolume s = phantom().labels;
  s.file = "shifted.nii";
  s.origin[0] += 0.2;  // within a voxel: resampled with a note
  const LabelVolume ok = io::resampleLabels(s, phantom().ct);
  ASSERT_FALSE(ok.notes.empty());
  EXPECT_NE(ok.notes.back().find("CT voxels inside it"), std::string::npos);
  s.origin[0] += 3.0;  // beyond a voxel
  EXPECT_NE(
      errorOf([&] { io::resampleLabels(s, phantom().ct); }).find("shifted.nii: frames disagree"),
      std::string::npos);
  // A rotation of 90 degrees about z (e.g. rows and columns swapped by an exporter).
  LabelVolume r = phantom().labels;
  r.file = "rotated.nii";
  r.direction = {0, -1, 0, 1, 0, 0, 0, 0, 1};
  EXPECT_NE(errorOf([&] { io::resampleLabels(r, phantom().ct); }).find("frames disagree"),
            std::string::npos);
  LabelVolume far;
  far.size = {10, 10, 10};
  far.origin = {500, 0, 0};
  far.file = "far.nii";
  far.layers.assign(1, std::vector<std::int32_t>(1000, 1));
  EXPECT_NE(errorOf([&] {
              io::resampleLabels(far, phantom().ct);
            }).find("far.nii: the label map (499.5..509.5"),
            std::string::npos);
}

TEST(StructureField, MatchesBruteForceDistanceToTheVoxels) {
  const LabelVolume& l = phantom().labels;
  for (const auto& seg : l.segments) {
    const auto field = io::structureDistanceField(l, seg);
    std::mt19937 rng(seg.label);
    std::uniform_real_distribution<double> ux(1, 29), uy(1, 24), uz(1, 24);
    double sumErr = 0;
    int n = 0;
    for (int t = 0; t < 150; ++t) {
      const core::Vec3 p{ux(rng), uy(rng), uz(rng)};
      const double brute = bruteDistanceToVoxels(l, seg.label, p);
      // Inside or at the boundary voxels: a different definition; beyond the padding (12 mm):
      // an upper bound by design.
      if (brute < 0.5 || brute > 11.5) continue;
      const double d = field->distance(p);
      EXPECT_NEAR(d, brute, 0.5) << seg.name << " at " << p[0] << "," << p[1] << "," << p[2];
      sumErr += std::abs(d - brute);
      ++n;
    }
    ASSERT_GT(n, 50);
    EXPECT_LT(sumErr / n, 0.1) << seg.name;
    // At voxel centres the map is exact.
    const core::Vec3 c = l.toPhysical({40, 10, 30});
    EXPECT_NEAR(field->distance(c), bruteDistanceToVoxels(l, seg.label, c), 1e-4);
  }
  // Analytic: the nerve is a cylinder of radius 1 about (15, 8); voxel centres inside lie
  // within half a voxel diagonal of its surface.
  const auto nerve = io::structureDistanceField(l, l.segments[0]);
  for (double d : {2.0, 3.5, 6.0}) {
    const core::Vec3 p{TemporalBonePhantom::kNerveX - d, TemporalBonePhantom::kNerveY, 12.0};
    EXPECT_NEAR(nerve->distance(p), d - TemporalBonePhantom::kNerveR, 0.45) << d;
  }
  EXPECT_LT(nerve->distance({TemporalBonePhantom::kNerveX, TemporalBonePhantom::kNerveY, 12}), 0);
}

TEST(StructureMonitor, PhantomApproachToTheFacialNerve) {
  // A 1 mm burr entering the mastoid from y = 0 toward the nerve canal (axis y = 8) at x = 15,
  // z = 12: burr-surface distance about 6 - y.
  const fs::path dir = freshDir("monitor_phantom");
  writeSegNrrd(phantom().labels, dir / "p.seg.nrrd");
  io::StructureInputs in;
  in.labelMap = dir / "p.seg.nrrd";
  const auto structures = io::loadStructures(in);
  ASSERT_EQ(structures.size(), 2u);
  core::StructureMonitor m(structures);
  std::vector<core::ToolPlacement> path;
  for (int k = 0; k <= 35; ++k) path.push_back({0.1 * k, {15, 0.2 * k, 12}, 1.0});
  const auto caps = core::sweepCapsules(path, 1.0, 1.0);
  double brute = 1e300;
  for (std::size_t i = 0; i < caps.size(); ++i) {
    m.observe(i, caps[i]);
    for (int s = 0; s <= 20; ++s) {
      const double t = s / 20.0;
      const core::Vec3 p{caps[i].a[0] + t * (caps[i].b[0] - caps[i].a[0]),
                         caps[i].a[1] + t * (caps[i].b[1] - caps[i].a[1]),
                         caps[i].a[2] + t * (caps[i].b[2] - caps[i].a[2])};
      brute = std::min(brute, bruteDistanceToVoxels(phantom().labels, 1, p) - 1.0);
    }
  }
  const auto& c = m.closest()[0];
  EXPECT_NEAR(c.distanceMm, brute, 0.5);                                // within one voxel
  EXPECT_NEAR(c.distanceMm, 6.0 - 7.0, 0.5);                            // analytic: y reaches 7
  EXPECT_NEAR(m.closest()[1].distanceMm, 17 - 2.5 - 7 - 1 - 0.0, 0.6);  // sinus: 6.5 mm
  std::vector<core::WarningLevel> levels;
  for (const auto& e : m.events()) {
    if (e.structure == 0) levels.push_back(e.level);
  }
  ASSERT_EQ(levels.size(), 3u);
  EXPECT_EQ(levels[0], core::WarningLevel::Approaching);
  EXPECT_EQ(levels[1], core::WarningLevel::InsideMargin);
  EXPECT_EQ(levels[2], core::WarningLevel::Touching);
}

// ---- the real TotalSegmentator CT (DICOM) and its segmentation -------------------------------

const fs::path kTotal = fs::path(TETDRILL_SHARED_DATA) / "ct/totalsegmentator-example";

TEST(RealLabelMap, TotalSegmentatorSegOnTheDicomGrid) {
  if (!fs::exists(kTotal)) GTEST_SKIP() << "no shared data";
  const io::CtVolume ct = io::loadCt(kTotal / "example_ct_dicom");
  const LabelVolume seg = io::loadLabelVolume(kTotal / "example_seg_dicom.nii.gz");
  const LabelVolume on = io::resampleLabels(seg, ct);
  EXPECT_TRUE(on.notes.empty()) << on.notes.front();  // the same lattice, rows reversed
  EXPECT_EQ(on.count(32), 23576u);
  EXPECT_EQ(on.count(79), 4911u);
  const auto centroid = [&](std::int32_t label) {
    core::Vec3 c{0, 0, 0};
    std::size_t n = 0;
    for (std::size_t k = 0; k < on.size[2]; ++k)
      for (std::size_t j = 0; j < on.size[1]; ++j)
        for (std::size_t i = 0; i < on.size[0]; ++i) {
          if (on.layers[0][on.index(i, j, k)] != label) continue;
          const core::Vec3 p = on.toPhysical({double(i), double(j), double(k)});
          for (int a = 0; a < 3; ++a) c[a] += p[a];
          ++n;
        }
    for (int a = 0; a < 3; ++a) c[a] /= double(n);
    return c;
  };
  const core::Vec3 t12 = centroid(32), cord = centroid(79);
  EXPECT_NEAR(t12[0], -9.7, 1.0);
  EXPECT_NEAR(t12[1], -107.8, 1.0);
  EXPECT_NEAR(t12[2], -790.8, 1.0);
  EXPECT_NEAR(cord[0], -6.9, 1.0);
  EXPECT_NEAR(cord[1], -90.5, 1.0);
  EXPECT_NEAR(cord[2], -786.1, 1.0);
  // The CT's bone is where T12 is: mean HU of T12 voxels well above soft tissue.
  double hu = 0;
  for (std::size_t i = 0; i < on.numVoxels(); ++i)
    if (on.layers[0][i] == 32) hu += ct.hu[i];
  EXPECT_GT(hu / 23576.0, 150.0);
}

}  // namespace
}  // namespace tetdrill::test
