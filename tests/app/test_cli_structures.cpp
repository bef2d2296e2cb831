// SPDX-License-Identifier: AGPL-3.0-or-later
// Structures at risk through the command line (issue 12): `tetdrill mesh --structures` on the
// temporal-bone phantom and on the real TotalSegmentator CT, `tetdrill drill --structures --stats`
// against brute-force distances to the structure's voxels, warning events in order, and bad
// input (one line, exit 2, nothing written); `--protect` and `tetdrill compare`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <vtkSmartPointer.h>
#include <vtkStaticCellLocator.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <utility>

#include <nlohmann/json.hpp>

#include "phantoms.h"
#include "structure_phantom.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/label_map.h"

#include "cli_run.h"

namespace fs = std::filesystem;

namespace tetdrill::test {
namespace {

nlohmann::json readJson(const fs::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

fs::path writeCsv(const fs::path& file, const std::vector<core::Vec3>& pts, double dt) {
  std::ofstream out(file);
  out.precision(10);
  out << "t,x,y,z\n";
  for (std::size_t i = 0; i < pts.size(); ++i) {
    out << dt * double(i) << "," << pts[i][0] << "," << pts[i][1] << "," << pts[i][2] << "\n";
  }
  return file;
}

// The centres of the voxels of `label` (patient frame, mm).
std::vector<core::Vec3> voxelCentres(const io::LabelVolume& labels, std::int32_t label) {
  std::vector<core::Vec3> voxels;
  for (std::size_t k = 0; k < labels.size[2]; ++k)
    for (std::size_t j = 0; j < labels.size[1]; ++j)
      for (std::size_t i = 0; i < labels.size[0]; ++i)
        if (labels.layers[0][labels.index(i, j, k)] == label) {
          voxels.push_back(labels.toPhysical({double(i), double(j), double(k)}));
        }
  return voxels;
}

// Brute force: burr-surface distance along the polyline (sampled every 0.05 mm) to the voxels of
// `label` (their centres), and where it is smallest.
double bruteClosest(const io::LabelVolume& labels, std::int32_t label,
                    const std::vector<core::Vec3>& path, double radius) {
  const std::vector<core::Vec3> voxels = voxelCentres(labels, label);
  double best = 1e300;
  for (std::size_t s = 0; s + 1 < path.size(); ++s) {
    const core::Vec3 a = path[s], b = path[s + 1];
    const double len = std::hypot(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    const int n = std::max(1, static_cast<int>(std::ceil(len / 0.05)));
    for (int t = 0; t <= n; ++t) {
      const double u = double(t) / n;
      const core::Vec3 p{a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]),
                         a[2] + u * (b[2] - a[2])};
      for (const auto& v : voxels) {
        best = std::min(best, std::hypot(p[0] - v[0], p[1] - v[1], p[2] - v[2]));
      }
    }
  }
  return best - radius;
}

// Brute force on the output mesh: points on a 0.2 mm grid around the path (within `reach` of
// it) that lie in the original mesh, within `near` mm of a voxel centre of `label`, and in no
// remaining sub-tet of `drilled`.
std::size_t pointsLostNearLabel(const fs::path& original, const fs::path& drilled,
                                const io::LabelVolume& labels, std::int32_t label,
                                const std::vector<core::Vec3>& path, double reach, double near) {
  std::vector<core::Vec3> voxels = voxelCentres(labels, label);
  const auto locator = [](const fs::path& file) {
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    reader->SetFileName(file.c_str());
    reader->Update();
    auto loc = vtkSmartPointer<vtkStaticCellLocator>::New();
    loc->SetDataSet(reader->GetOutput());
    loc->BuildLocator();
    return std::make_pair(loc, vtkSmartPointer<vtkUnstructuredGrid>(reader->GetOutput()));
  };
  const auto [inOriginal, og] = locator(original);
  const auto [inDrilled, dg] = locator(drilled);
  core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const auto& p : path)
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a] - reach);
      hi[a] = std::max(hi[a], p[a] + reach);
    }
  // Only the voxels that can be near a tested point.
  std::erase_if(voxels, [&](const core::Vec3& v) {
    for (int a = 0; a < 3; ++a) {
      if (v[a] < lo[a] - near || v[a] > hi[a] + near) return true;
    }
    return false;
  });
  std::size_t lost = 0;
  const double h = 0.2;
  for (double z = lo[2]; z <= hi[2]; z += h)
    for (double y = lo[1]; y <= hi[1]; y += h)
      for (double x = lo[0]; x <= hi[0]; x += h) {
        double p[3] = {x + 0.0123, y + 0.0234, z + 0.0345};
        double dPath = 1e300;
        for (std::size_t s = 0; s + 1 < path.size(); ++s) {
          const core::Vec3 a = path[s], b = path[s + 1];
          double t = 0, l2 = 0;
          for (int c = 0; c < 3; ++c) {
            t += (p[c] - a[c]) * (b[c] - a[c]);
            l2 += (b[c] - a[c]) * (b[c] - a[c]);
          }
          t = std::clamp(t / l2, 0.0, 1.0);
          dPath = std::min(
              dPath, std::hypot(p[0] - a[0] - t * (b[0] - a[0]), p[1] - a[1] - t * (b[1] - a[1]),
                                p[2] - a[2] - t * (b[2] - a[2])));
        }
        if (dPath > reach) continue;
        bool isNear = false;
        for (const auto& v : voxels) {
          if (std::hypot(p[0] - v[0], p[1] - v[1], p[2] - v[2]) < near) {
            isNear = true;
            break;
          }
        }
        if (!isNear || inOriginal->FindCell(p) < 0) continue;
        if (inDrilled->FindCell(p) < 0) ++lost;
      }
  return lost;
}

void expectEventsInOrder(const nlohmann::json& events, const std::string& structure) {
  std::size_t lastStep = 0;
  int lastLevel = 0;
  const std::vector<std::string> names{"clear", "approaching", "inside_margin", "touching"};
  std::vector<std::string> seen;
  for (const auto& e : events) {
    if (e["structure"] != structure) continue;
    EXPECT_GE(e["step"].get<std::size_t>(), lastStep);
    lastStep = e["step"].get<std::size_t>();
    const auto level = std::find(names.begin(), names.end(), e["level"].get<std::string>());
    ASSERT_NE(level, names.end());
    EXPECT_EQ(e["previous"].get<std::string>(), names[static_cast<std::size_t>(lastLevel)]);
    lastLevel = static_cast<int>(level - names.begin());
    seen.push_back(*level);
  }
  // Straight in: each level once, in order of severity.
  ASSERT_GE(seen.size(), 3u);
  EXPECT_EQ(seen[0], "approaching");
  EXPECT_EQ(seen[1], "inside_margin");
  EXPECT_EQ(seen[2], "touching");
}

const nlohmann::json& structureEntry(const nlohmann::json& stats, const std::string& name) {
  for (const auto& s : stats["structures"]) {
    if (s["name"] == name) return s;
  }
  static const nlohmann::json none;
  ADD_FAILURE() << "no structure " << name;
  return none;
}

// ---- the temporal-bone phantom ---------------------------------------------------------------

class PhantomCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // One folder per process: ctest runs this suite's tests in parallel processes.
    dir_ = new fs::path(freshDir("cli_structures_phantom_" + std::to_string(::getpid())));
    const TemporalBonePhantom p = makeTemporalBonePhantom();
    writeNifti(p.ct, *dir_ / "ct.nii.gz");
    writeSegNrrd(p.labels, *dir_ / "temporal.seg.nrrd");
    labels_ = new io::LabelVolume(p.labels);
  }
  static void TearDownTestSuite() {
    delete dir_;
    delete labels_;
  }
  static fs::path* dir_;
  static io::LabelVolume* labels_;
};
fs::path* PhantomCli::dir_ = nullptr;
io::LabelVolume* PhantomCli::labels_ = nullptr;

TEST_F(PhantomCli, MeshWritesProtectedSurfacesAndDrillReportsTheClosestApproach) {
  const fs::path& d = *dir_;
  CliRun r = run("mesh " + q(d / "ct.nii.gz") + " --threshold 0 --structures " +
                     q(d / "temporal.seg.nrrd") + " --target-triangles 4000 -o " +
                     q(d / "bone.vtu") + " --stats " + q(d / "mesh.json"),
                 d);
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(d / "bone-structures.vtp"));
  const auto mesh = readJson(d / "mesh.json");
  ASSERT_EQ(mesh["structures"].size(), 2u);
  for (const auto& s : mesh["structures"]) {
    EXPECT_FALSE(s["bone"].get<bool>());
    EXPECT_GT(s["surface_triangles"].get<int>(), 100) << s["name"];
  }
  // A 1 mm burr from outside the block (y = 0) toward the facial nerve canal (axis y = 8).
  const std::vector<core::Vec3> path{{15, 0, 12}, {15, 4, 12}, {15, 7.2, 12}};
  writeCsv(d / "path.csv", path, 0.5);
  r = run("drill --mesh " + q(d / "bone.vtu") + " --path " + q(d / "path.csv") +
              " --radius 1 --dmax 3 --structures " + q(d / "temporal.seg.nrrd") + " -o " +
              q(d / "drilled.vtu") + " --stats " + q(d / "drill.json"),
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("facial_nerve: closest approach"), std::string::npos) << r.err;
  const auto stats = readJson(d / "drill.json");
  const auto& nerve = structureEntry(stats, "facial_nerve");
  const double got = nerve["closest_approach"]["distance_mm"].get<double>();
  const double brute = bruteClosest(*labels_, 1, path, 1.0);
  EXPECT_NEAR(got, brute, 0.5) << "more than one voxel (0.5 mm) from the brute force";
  EXPECT_NEAR(got, 8 - 7.2 - 1 - 1, 0.5);  // analytic: the canal's surface at y = 7
  expectEventsInOrder(stats["warning_events"], "facial_nerve");
  const auto& sinus = structureEntry(stats, "sigmoid_sinus");
  EXPECT_NEAR(sinus["closest_approach"]["distance_mm"].get<double>(),
              bruteClosest(*labels_, 2, path, 1.0), 0.5);
  EXPECT_GT(stats["removed_volume_mm3"].get<double>(), 0.0);
}

TEST_F(PhantomCli, BadInputIsOneLineExitTwoAndNothingWritten) {
  const fs::path& d = *dir_;
  // A label map in another frame: the phantom's map moved by 20 mm.
  io::LabelVolume moved = *labels_;
  moved.origin[0] += 20.0;
  writeSegNrrd(moved, d / "moved.seg.nrrd");
  // Label values not in the table.
  writeLabelImage(*labels_, d / "plain.nii.gz");
  std::ofstream(d / "table.json") << R"({"1": "facial_nerve"})";
  // A corrupt Slicer header.
  writeSegNrrd(*labels_, d / "corrupt.seg.nrrd", {"Segment2_Name:=x", "Segment2_Layer:=-4"});
  const std::vector<std::pair<std::string, std::string>> cases{
      {"--structures " + q(d / "moved.seg.nrrd"), "frames disagree"},
      {"--structures " + q(d / "plain.nii.gz") + " --label-table " + q(d / "table.json"),
       "label values not in the table: 2"},
      {"--structures " + q(d / "temporal.seg.nrrd") + " --structure 9=dura",
       "empty structure 'dura'"},
      {"--structures " + q(d / "corrupt.seg.nrrd"), "corrupt segmentation header"},
      {"--structures " + q(d / "temporal.seg.nrrd") + " --margin -1", "--margin"},
  };
  for (const auto& [opts, what] : cases) {
    fs::remove(d / "bad.vtu");
    fs::remove(d / "bad-structures.vtp");
    const CliRun r = run("mesh " + q(d / "ct.nii.gz") + " --threshold 0 " + opts + " -o " +
                             q(d / "bad.vtu") + " --stats " + q(d / "bad.json"),
                         d);
    EXPECT_EQ(r.code, 2) << opts << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << opts << ": " << r.err;
    EXPECT_FALSE(fs::exists(d / "bad.vtu")) << opts;
    EXPECT_FALSE(fs::exists(d / "bad-structures.vtp")) << opts;
    EXPECT_FALSE(fs::exists(d / "bad.json")) << opts;
    // The drill command refuses the same input the same way (it has no CT: its frame is the
    // label map's own, so a map in another frame is the mesh command's to find).
    if (what == "frames disagree") continue;
    const CliRun rd =
        run("drill --mesh cube12 --at 0,0,0 --radius 1 " + opts + " -o " + q(d / "bad.vtu"), d);
    EXPECT_EQ(rd.code, 2) << opts << ": " << rd.err;
    EXPECT_NE(rd.err.find(what), std::string::npos) << opts << ": " << rd.err;
    EXPECT_FALSE(fs::exists(d / "bad.vtu")) << opts;
  }
}

// ---- the real TotalSegmentator CT (DICOM) with its segmentation: a pedicle-like path into T12
// toward the spinal cord ----------------------------------------------------------------------

TEST(TotalSegmentatorCli, PedicleLikePathIntoT12TowardTheCord) {
  const fs::path data = fs::path(TETDRILL_SHARED_DATA) / "ct/totalsegmentator-example";
  if (!fs::exists(data)) GTEST_SKIP() << "no shared data";
  const fs::path d = freshDir("cli_structures_t12");
  const fs::path seg = data / "example_seg_dicom.nii.gz";
  const fs::path table =
      fs::path(TETDRILL_SOURCE_DIR) / "data/structures/totalsegmentator-total-v2.tsv";
  const std::string structures =
      "--structures " + q(seg) + " --label-table " + q(table) + " --structure 79 --bone-labels 32";
  CliRun r = run("mesh " + q(data / "example_ct_dicom") + " --roi -40,-155,-805,30,-45,-772 " +
                     structures + " --target-triangles 6000 -o " + q(d / "t12.vtu") + " --stats " +
                     q(d / "mesh.json"),
                 d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto mesh = readJson(d / "mesh.json");
  ASSERT_EQ(mesh["structures"].size(), 2u);
  EXPECT_EQ(mesh["structures"][0]["name"], "spinal_cord");
  EXPECT_EQ(mesh["structures"][1]["name"], "vertebrae_T12");
  EXPECT_GT(mesh["structures"][1]["tets"].get<int>(), 100);  // tets keep the T12 label
  ASSERT_TRUE(fs::exists(d / "t12-structures.vtp"));
  // Posterolateral entry, anteromedially toward the canal (the cord's right edge is at x = 4.4).
  const std::vector<core::Vec3> path{{16, -66, -790}, {10, -78, -790}, {3.0, -91, -790}};
  writeCsv(d / "pedicle.csv", path, 1.0);
  r = run("drill --mesh " + q(d / "t12.vtu") + " --path " + q(d / "pedicle.csv") +
              " --radius 1.5 --dmax 3 " + structures + " -o " + q(d / "drilled.vtu") + " --stats " +
              q(d / "drill.json"),
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto stats = readJson(d / "drill.json");
  ASSERT_EQ(stats["structures"].size(), 1u);  // T12 is bone, not a structure at risk
  const auto& cord = structureEntry(stats, "spinal_cord");
  const io::LabelVolume labels = io::loadLabelVolume(seg);
  const double brute = bruteClosest(labels, 79, path, 1.5);
  const double got = cord["closest_approach"]["distance_mm"].get<double>();
  EXPECT_NEAR(got, brute, 0.977) << "more than one voxel from the brute force";
  std::cerr << "[ t12 ] closest approach to the cord " << got << " mm, brute force " << brute
            << " mm\n";
  expectEventsInOrder(stats["warning_events"], "spinal_cord");
  EXPECT_GT(stats["removed_volume_mm3"].get<double>(), 0.0);

  // The same path through the real-time simulator (scripted device, 2 s): the same closest
  // approach, the same events, and the force (contact + virtual fixture) within the limit.
  writeCsv(d / "hand.csv", path, 1.0);
  r = run("simulate --mesh " + q(d / "t12.vtu") +
              " --device scripted:" + (d / "hand.csv").string() + " --radius 1.5 --dmax 3 " +
              structures + " --stats " + q(d / "sim.json"),
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto sim = readJson(d / "sim.json");
  const double simClosest =
      structureEntry(sim, "spinal_cord")["closest_approach"]["distance_mm"].get<double>();
  EXPECT_NEAR(simClosest, got, 0.1);
  expectEventsInOrder(sim["warning_events"], "spinal_cord");
  EXPECT_LE(sim["max_force_n"].get<double>(), sim["force_limit_n"].get<double>() * (1 + 1e-12));

  // Safe planning: the same path with --protect and a 2 mm margin. Oracle on the output mesh:
  // every point of the original bone whose brute-force distance to the cord's voxel centres is
  // below 1 mm (a voxel inside the 2 mm margin, whatever the field's interpolation) is still in
  // a remaining sub-tet; without --protect some of them are drilled away (positive control).
  const std::string margin2 = structures + " --margin 2";
  for (const bool protect : {false, true}) {
    const std::string tag = protect ? "protected" : "open";
    r = run("drill --mesh " + q(d / "t12.vtu") + " --path " + q(d / "pedicle.csv") +
                " --radius 1.5 --dmax 3 " + margin2 + (protect ? " --protect" : "") + " -o " +
                q(d / (tag + ".vtu")) + " --stats " + q(d / (tag + ".json")),
            d);
    ASSERT_EQ(r.code, 0) << r.err;
    const auto ps = readJson(d / (tag + ".json"));
    EXPECT_EQ(ps["protect"].get<bool>(), protect);
    const double within =
        structureEntry(ps, "spinal_cord")["removed_within_margin_mm3"].get<double>();
    std::cerr << "[ t12 ] " << tag << ": removed " << ps["removed_volume_mm3"].get<double>()
              << " mm3, " << within << " mm3 of it within the cord's 2 mm margin\n";
    EXPECT_GT(ps["removed_volume_mm3"].get<double>(), 1.0);
    if (protect) {
      EXPECT_EQ(within, 0.0);
      EXPECT_NE(r.err.find("--protect stopped the cut at the margin of spinal_cord"),
                std::string::npos)
          << r.err;
    } else {
      EXPECT_GT(within, 0.1);
    }
    const std::size_t lost =
        pointsLostNearLabel(d / "t12.vtu", d / (tag + ".vtu"), labels, 79, path, 1.5, 1.0);
    std::cerr << "[ t12 ] " << tag << ": " << lost
              << " grid points within 1 mm of the cord's voxels drilled away\n";
    if (protect) {
      EXPECT_EQ(lost, 0u) << "points within 1 mm of the cord were drilled despite --protect";
    } else {
      EXPECT_GT(lost, 0u) << "the path does not reach the margin: no control";
    }
  }
  // The simulator honours --protect too (its budget steps erase only what the margin allows).
  r = run("simulate --mesh " + q(d / "t12.vtu") +
              " --device scripted:" + (d / "hand.csv").string() + " --radius 1.5 --dmax 3 " +
              margin2 + " --protect --stats " + q(d / "sim-protected.json"),
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto sp = readJson(d / "sim-protected.json");
  EXPECT_TRUE(sp["protect"].get<bool>());
  EXPECT_GT(sp["removed_volume_mm3"].get<double>(), 1.0);
  EXPECT_EQ(structureEntry(sp, "spinal_cord")["removed_within_margin_mm3"].get<double>(), 0.0);
}

}  // namespace
}  // namespace tetdrill::test

namespace tetdrill::test {
namespace {

// ---- `tetdrill compare` (issue 12, for educators): two drilled cavities of cube12 ------------

TEST(CompareCli, WritesJsonAndPictureAndRejectsBadInputWithNothingWritten) {
  const fs::path d = freshDir("cli_compare");
  writeCsv(d / "a.csv", {{-3, 0, 0}, {3, 0, 0}}, 1.0);
  writeCsv(d / "b.csv", {{-3, 0.6, 0.3}, {3.5, 0.8, 0.3}}, 1.0);
  for (const char* n : {"a", "b"}) {
    const CliRun r = run("drill --mesh cube12 --path " + q(d / (std::string(n) + ".csv")) +
                             " --radius 2 --dmax 4 -o " + q(d / (std::string(n) + ".vtu")),
                         d);
    ASSERT_EQ(r.code, 0) << r.err;
  }
  CliRun r =
      run("compare " + q(d / "a.vtu") + " " + q(d / "b.vtu") + " --original cube12 --stats " +
              q(d / "c.json") + " --png " + q(d / "c.png") + " --size 640x480",
          d);
  ASSERT_EQ(r.code, 0) << r.err;
  const auto c = readJson(d / "c.json");
  EXPECT_GT(c["dice"].get<double>(), 0.5);
  EXPECT_LT(c["dice"].get<double>(), 1.0);
  EXPECT_GT(c["hausdorff95_mm"].get<double>(), 0.1);
  EXPECT_LT(c["hausdorff95_mm"].get<double>(), 2.0);
  EXPECT_NEAR(c["volume_difference_mm3"].get<double>(),
              c["volume_b_mm3"].get<double>() - c["volume_a_mm3"].get<double>(), 1e-9);
  ASSERT_TRUE(fs::exists(d / "c.png"));
  EXPECT_GT(fs::file_size(d / "c.png"), 20000u);  // a picture, not an empty frame
  // Bad input: one line, exit 2, neither output written.
  std::ofstream(d / "text.vtu") << "not a mesh\n";
  const std::vector<std::pair<std::string, std::string>> cases{
      {q(d / "a.vtu") + " " + q(d / "a.csv") + " --original cube12", "not a .vtu"},
      {q(d / "a.vtu") + " " + q(d / "text.vtu") + " --original cube12", "text.vtu"},
      {q(d / "a.vtu") + " " + q(d / "b.vtu") + " --original " + q(d / "a.vtu"),
       "different original mesh"},
  };
  for (const auto& [args, what] : cases) {
    fs::remove(d / "bad.json");
    fs::remove(d / "bad.png");
    r = run("compare " + args + " --stats " + q(d / "bad.json") + " --png " + q(d / "bad.png"), d);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_NE(r.err.find(what), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(d / "bad.json"));
    EXPECT_FALSE(fs::exists(d / "bad.png"));
  }
}

}  // namespace
}  // namespace tetdrill::test
