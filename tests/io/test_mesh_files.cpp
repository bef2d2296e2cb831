// SPDX-License-Identifier: AGPL-3.0-or-later
// VTU/VTK/STL/VTP readers and writers: round trips, VTK's own reference files, rejection of
// cell types we cannot use, and atomic writes.
#include <gtest/gtest.h>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkSmartPointer.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <filesystem>
#include <fstream>

#include "tetdrill/core/error.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/io/vtk_convert.h"

namespace fs = std::filesystem;
using namespace tetdrill;

namespace {

const fs::path kRef = fs::path(TETDRILL_SHARED_DATA) / "vtu-reference";

fs::path outDir(const std::string& name) {
  fs::path dir = fs::path(TETDRILL_TEST_OUTPUT) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

core::TetMesh twoTets() {
  core::TetMesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, 1, 1};
  m.tets = {{0, 1, 2, 3}, {1, 2, 3, 4}};
  m.density = {1000.f, -200.5f};
  m.material = {1, 7};
  return m;
}

}  // namespace

TEST(MeshFiles, VtuRoundTripKeepsGeometryAndCellData) {
  const fs::path dir = outDir("roundtrip");
  core::TetMesh in = twoTets();
  core::validateAndOrient(in, "test");
  io::writeTetMeshVtu(in, dir / "m.vtu");
  core::TetMesh out = io::readTetMesh(dir / "m.vtu");
  ASSERT_EQ(out.numPoints(), in.numPoints());
  ASSERT_EQ(out.numTets(), in.numTets());
  EXPECT_EQ(out.points, in.points);
  EXPECT_EQ(out.tets, in.tets);
  EXPECT_EQ(out.density, in.density);
  EXPECT_EQ(out.material, in.material);
  EXPECT_NEAR(core::totalVolume(out), core::totalVolume(in), 1e-12);
  // Only the final file is left: no temporary files.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++files;
  }
  EXPECT_EQ(files, 1);
}

TEST(MeshFiles, ReaderOrientsNegativeTets) {
  const fs::path dir = outDir("orient");
  core::TetMesh in = twoTets();
  in.tets[0] = {1, 0, 2, 3};  // negative orientation
  io::writeTetMeshVtu(in, dir / "neg.vtu");
  core::TetMesh out = io::readTetMesh(dir / "neg.vtu");
  for (const auto& t : out.tets) {
    EXPECT_GT(
        core::signedVolume(out.point(t[0]), out.point(t[1]), out.point(t[2]), out.point(t[3])),
        0.0);
  }
}

TEST(MeshFiles, AcceptsEveryTetraEncodingVtkWrites) {
  // appended raw, UInt64 header, v1.0
  core::TetMesh a = io::readTetMesh(kRef / "Tetrahedron.vtu");
  EXPECT_EQ(a.numTets(), 96u);
  EXPECT_EQ(a.numPoints(), 35u);
  // appended + zlib, UInt32 header, v0.1
  core::TetMesh b = io::readTetMesh(kRef / "Cells" / "Tetra.vtu");
  EXPECT_EQ(b.numTets(), 1u);
  // legacy .vtk
  core::TetMesh c = io::readTetMesh(kRef / "Cells" / "Tetra.vtk");
  EXPECT_EQ(c.numTets(), 1u);
  EXPECT_NEAR(core::totalVolume(b), core::totalVolume(c), 1e-9);
  // ASCII (tetra.vtu in the reference set holds quadratic tets): VTK writes one for us.
  const fs::path dir = outDir("ascii");
  {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    core::TetMesh m = io::readTetMesh(kRef / "Tetrahedron.vtu");
    writer->SetInputData(io::toUnstructuredGrid(m));
    writer->SetDataModeToAscii();
    writer->SetFileName((dir / "ascii.vtu").c_str());
    ASSERT_EQ(writer->Write(), 1);
  }
  core::TetMesh d = io::readTetMesh(dir / "ascii.vtu");
  EXPECT_EQ(d.numTets(), 96u);
  EXPECT_NEAR(core::totalVolume(d), core::totalVolume(a), 1e-5);
  for (const core::TetMesh* m : {&a, &b, &c, &d}) EXPECT_GT(core::totalVolume(*m), 0.0);
}

TEST(MeshFiles, RejectsNonTetraCellsWithMessage) {
  for (const fs::path& f :
       {kRef / "tetra.vtu", kRef / "QuadraticTetra.vtu", kRef / "quadraticTetra01.vtu",
        kRef / "polyhedron2pieces.vtu", kRef / "Hexahedron.vtu", kRef / "Wedge.vtu",
        kRef / "Cells" / "Pyramid.vtk", kRef / "Cells" / "Voxel.vtu",
        kRef / "Cells" / "Triangle.vtu"}) {
    try {
      (void)io::readTetMesh(f);
      ADD_FAILURE() << f << " was accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(f.filename().string()), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

TEST(MeshFiles, RejectsMissingCorruptAndUnknownFiles) {
  const fs::path dir = outDir("corrupt");
  EXPECT_THROW((void)io::readTetMesh(dir / "missing.vtu"), InputError);
  { std::ofstream(dir / "junk.vtu") << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Unstruct"; }
  EXPECT_THROW((void)io::readTetMesh(dir / "junk.vtu"), InputError);
  { std::ofstream(dir / "junk.vtk") << "# vtk DataFile Version 3.0\nx\nASCII\nDATASET POLYDATA\n"; }
  EXPECT_THROW((void)io::readTetMesh(dir / "junk.vtk"), InputError);
  // Truncate a valid binary file.
  io::writeTetMeshVtu(twoTets(), dir / "full.vtu");
  const auto size = fs::file_size(dir / "full.vtu");
  fs::copy_file(dir / "full.vtu", dir / "cut.vtu");
  fs::resize_file(dir / "cut.vtu", size * 2 / 3);
  EXPECT_THROW((void)io::readTetMesh(dir / "cut.vtu"), InputError);
  { std::ofstream(dir / "m.obj") << "v 0 0 0\n"; }
  EXPECT_THROW((void)io::readTetMesh(dir / "m.obj"), InputError);
}

TEST(MeshFiles, FailedWriteLeavesNothing) {
  const fs::path dir = outDir("atomic");
  EXPECT_THROW(io::writeTetMeshVtu(twoTets(), dir / "nofolder" / "m.vtu"), InputError);
  EXPECT_THROW(io::writeSurface(core::SurfaceMesh{}, dir / "s.ply"), InputError);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(MeshFiles, SurfaceRoundTripVtpAndStl) {
  const fs::path dir = outDir("surface");
  core::SurfaceMesh s;
  s.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  s.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  s.rootId = {0, 0, 1, 5};
  io::writeSurface(s, dir / "s.vtp");
  io::writeSurface(s, dir / "s.stl");
  core::SurfaceMesh a = io::readSurface(dir / "s.vtp");
  core::SurfaceMesh b = io::readSurface(dir / "s.stl");
  EXPECT_EQ(a.points, s.points);
  EXPECT_EQ(a.triangles, s.triangles);
  EXPECT_EQ(b.triangles.size(), 4u);
  EXPECT_EQ(b.points.size(), 12u);  // STL duplicates points; the reader merges them
  auto poly = io::toPolyData(s);
  ASSERT_NE(poly->GetCellData()->GetArray("root_id"), nullptr);
  EXPECT_EQ(poly->GetCellData()->GetArray("root_id")->GetComponent(3, 0), 5.0);
}

TEST(MeshFiles, SubTetsVtuCarriesHierarchyArrays) {
  const fs::path dir = outDir("subtets");
  core::SubTetMesh m;
  m.points = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  m.tets = {{0, 1, 2, 3}};
  m.rootId = {3};
  m.depth = {2};
  m.nodeIndex = {(1ull << 40) + 5};
  m.density = {812.f};
  io::writeSubTetsVtu(m, dir / "sub.vtu");
  auto grid = io::toUnstructuredGrid(m);
  for (const char* name : {"root_id", "depth", "node_index", "density"}) {
    EXPECT_NE(grid->GetCellData()->GetArray(name), nullptr) << name;
  }
  EXPECT_EQ(grid->GetCellData()->GetArray("node_index")->GetComponent(0, 0),
            static_cast<double>((1ull << 40) + 5));
  core::TetMesh back = io::readTetMesh(dir / "sub.vtu");
  EXPECT_EQ(back.numTets(), 1u);
  EXPECT_EQ(back.density, m.density);
}

TEST(MeshFiles, ReadsFemurOff) {
  core::SurfaceMesh s = io::readSurface(fs::path(TETDRILL_SHARED_DATA) / "meshes" / "tetgentests" /
                                        "cgal" / "femur.off");
  EXPECT_EQ(s.points.size() / 3, 3897u);
  EXPECT_EQ(s.triangles.size(), 7798u);
}
