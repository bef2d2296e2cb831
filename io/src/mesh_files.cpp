// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/io/mesh_files.h"

#include <vtkCleanPolyData.h>
#include <vtkOBJReader.h>
#include <vtkPolyData.h>
#include <vtkSTLReader.h>
#include <vtkSTLWriter.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkUnstructuredGridReader.h>
#include <vtkUnstructuredGridWriter.h>
#include <vtkXMLPolyDataReader.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <new>
#include <sstream>
#include <string>

#include "library_capture.h"
#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/io/vtk_convert.h"
#include "vtk_errors.h"
#include "vtk_file_checks.h"

namespace tetdrill::io {
namespace {

namespace fs = std::filesystem;

void requireReadableFile(const fs::path& file) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(file.string() + ": no such file");
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string() + ": not a regular file");
  if (fs::file_size(file, ec) == 0) throw InputError(file.string() + ": empty file");
}

// Writes with any VTK writer (FileName/Write API), turning VTK failures into ProcessingError.
template <typename Writer>
void runWriter(Writer* writer, const fs::path& temp, const fs::path& file) {
  auto catcher = vtkSmartPointer<detail::VtkErrorCatcher>::New();
  catcher->watch(writer);
  writer->SetFileName(temp.c_str());
  const int ok = writer->Write();
  if (ok == 0 || catcher->failed()) {
    throw ProcessingError(file.string() + ": cannot write (" +
                          (catcher->failed() ? catcher->message() : "VTK writer failed") + ")");
  }
}

void writeGridVtu(vtkUnstructuredGrid* grid, const fs::path& file) {
  core::writeAtomically(file, [&](const fs::path& temp) {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    writer->SetInputData(grid);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();  // raw binary, zlib-compressed blocks (VTK's default codec)
    writer->SetHeaderTypeToUInt64();
    runWriter(writer.Get(), temp, file);
  });
}

core::SurfaceMesh readOff(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open");
  // Comments (#...) are allowed anywhere; tokens are whitespace separated.
  std::stringstream clean;
  std::string line;
  while (std::getline(in, line)) {
    if (auto pos = line.find('#'); pos != std::string::npos) line.resize(pos);
    clean << line << '\n';
  }
  std::string magic;
  clean >> magic;
  if (magic != "OFF") throw InputError(file.string() + ": not an OFF file (no OFF header)");
  long long nv = -1, nf = -1, ne = -1;
  clean >> nv >> nf >> ne;
  if (!clean || nv <= 0 || nf <= 0) throw InputError(file.string() + ": bad OFF counts");
  core::SurfaceMesh s;
  s.points.resize(static_cast<std::size_t>(nv) * 3);
  for (auto& x : s.points) {
    if (!(clean >> x)) throw InputError(file.string() + ": truncated vertex list");
  }
  s.triangles.reserve(static_cast<std::size_t>(nf));
  for (long long f = 0; f < nf; ++f) {
    long long k = 0;
    if (!(clean >> k) || k < 3) throw InputError(file.string() + ": bad face " + std::to_string(f));
    std::vector<std::uint32_t> ids(static_cast<std::size_t>(k));
    for (auto& id : ids) {
      long long v = -1;
      if (!(clean >> v) || v < 0 || v >= nv) {
        throw InputError(file.string() + ": face " + std::to_string(f) + " has a bad vertex id");
      }
      id = static_cast<std::uint32_t>(v);
    }
    clean.ignore(std::numeric_limits<std::streamsize>::max(), '\n');  // optional colours
    for (std::size_t i = 1; i + 1 < ids.size(); ++i)
      s.triangles.push_back({ids[0], ids[i], ids[i + 1]});
  }
  return s;
}

}  // namespace

core::TetMesh readTetMesh(const fs::path& file) {
  requireReadableFile(file);
  const std::string ext = core::lowerExtension(file);
  auto catcher = vtkSmartPointer<detail::VtkErrorCatcher>::New();
  const detail::LibraryMessages captured;  // the inner XML parser reports the first cause
  const auto why = [&] {
    return !captured.lines().empty() ? captured.lines().front()
           : catcher->failed()       ? catcher->message()
                                     : std::string("corrupt file");
  };
  // VTK allocates what the file's data announce (the connectivity length is the last entry of
  // the offsets array): an absurd length ends in std::bad_alloc (tests/corpus/fuzz_mesh_vtu).
  const auto update = [&](vtkAlgorithm* reader) {
    try {
      reader->Update();
    } catch (const std::bad_alloc&) {
      throw InputError(file.string() +
                       ": cannot read (its data announce more than fits in memory)");
    }
  };
  vtkSmartPointer<vtkUnstructuredGrid> grid;
  if (ext == ".vtu") {
    auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
    catcher->watch(reader);
    reader->SetFileName(file.c_str());
    if (reader->CanReadFile(file.c_str()) == 0) {
      throw InputError(file.string() + ": not a VTK XML unstructured grid file");
    }
    detail::checkVtuSizes(file);
    update(reader);
    if (catcher->failed() || reader->GetErrorCode() != 0) {
      throw InputError(file.string() + ": cannot read (" + why() + ")");
    }
    grid = reader->GetOutput();
  } else if (ext == ".vtk") {
    auto reader = vtkSmartPointer<vtkUnstructuredGridReader>::New();
    catcher->watch(reader);
    reader->SetFileName(file.c_str());
    if (reader->IsFileUnstructuredGrid() == 0) {
      throw InputError(file.string() + ": not a legacy VTK unstructured grid");
    }
    detail::checkLegacyVtkSizes(file);
    update(reader);
    if (catcher->failed() || reader->GetErrorCode() != 0) {
      throw InputError(file.string() + ": cannot read (" + why() + ")");
    }
    grid = reader->GetOutput();
  } else {
    throw InputError(file.string() + ": unknown tetrahedral mesh format '" + ext +
                     "' (expected .vtu or .vtk)");
  }
  const std::string what = file.string();
  core::TetMesh mesh = fromUnstructuredGrid(grid, what.c_str());
  core::validateAndOrient(mesh, what.c_str());
  return mesh;
}

void writeTetMeshVtu(const core::TetMesh& mesh, const fs::path& file) {
  if (mesh.tets.empty())
    throw InputError(file.string() + ": refusing to write a mesh without tets");
  writeGridVtu(toUnstructuredGrid(mesh), file);
}

void writeSubTetsVtu(const core::SubTetMesh& mesh, const fs::path& file) {
  // An empty remainder (everything drilled away) is a valid state: write an empty grid.
  writeGridVtu(toUnstructuredGrid(mesh), file);
}

void writeSurface(const core::SurfaceMesh& surface, const fs::path& file) {
  const std::string ext = core::lowerExtension(file);
  auto poly = toPolyData(surface);
  if (ext == ".vtp") {
    core::writeAtomically(file, [&](const fs::path& temp) {
      auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
      writer->SetInputData(poly);
      writer->SetDataModeToAppended();
      writer->EncodeAppendedDataOff();
      writer->SetHeaderTypeToUInt64();
      runWriter(writer.Get(), temp, file);
    });
  } else if (ext == ".stl") {
    core::writeAtomically(file, [&](const fs::path& temp) {
      auto writer = vtkSmartPointer<vtkSTLWriter>::New();
      writer->SetInputData(poly);
      writer->SetFileTypeToBinary();
      runWriter(writer.Get(), temp, file);
    });
  } else {
    throw InputError(file.string() + ": unknown surface format '" + ext +
                     "' (expected .vtp or .stl)");
  }
}

core::SurfaceMesh readSurface(const fs::path& file) {
  requireReadableFile(file);
  const std::string ext = core::lowerExtension(file);
  if (ext == ".off") return readOff(file);
  auto catcher = vtkSmartPointer<detail::VtkErrorCatcher>::New();
  const detail::LibraryMessages captured;
  const auto why = [&] {
    return !captured.lines().empty() ? captured.lines().front()
           : catcher->failed()       ? catcher->message()
                                     : std::string("corrupt file");
  };
  vtkSmartPointer<vtkPolyData> poly;
  auto check = [&](vtkAlgorithm* reader) {
    if (catcher->failed() || reader->GetErrorCode() != 0) {
      throw InputError(file.string() + ": cannot read (" + why() + ")");
    }
  };
  // Runs a configured reader on the file (its output outlives it, held by `poly`).
  const auto read = [&](auto* reader) -> vtkPolyData* {
    catcher->watch(reader);
    reader->SetFileName(file.c_str());
    reader->Update();
    check(reader);
    return reader->GetOutput();
  };
  if (ext == ".stl") {
    auto reader = vtkSmartPointer<vtkSTLReader>::New();
    reader->MergingOn();
    poly = read(reader.Get());
  } else if (ext == ".vtp") {
    auto reader = vtkSmartPointer<vtkXMLPolyDataReader>::New();
    poly = read(reader.Get());
  } else if (ext == ".obj") {
    auto reader = vtkSmartPointer<vtkOBJReader>::New();
    // OBJ splits vertices by normal/texture index: merge coincident points.
    auto clean = vtkSmartPointer<vtkCleanPolyData>::New();
    clean->SetInputData(read(reader.Get()));
    clean->PointMergingOn();
    clean->SetTolerance(0.0);
    clean->Update();
    poly = clean->GetOutput();
  } else {
    throw InputError(file.string() + ": unknown surface format '" + ext +
                     "' (expected .off, .stl, .vtp or .obj)");
  }
  const std::string what = file.string();
  return fromPolyData(poly, what.c_str());
}

}  // namespace tetdrill::io
