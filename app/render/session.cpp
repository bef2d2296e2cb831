// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/session.h"

#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <system_error>

#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/io/mesh_files.h"

namespace tetdrill::render {

namespace {

constexpr const char* kMagic = "TETDRILL-SESSION 1";

bool startsWithMagic(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string line;
  return in && std::getline(in, line) && line == kMagic;
}

}  // namespace

void saveSession(const std::filesystem::path& file, const core::HierarchicalMesh& mesh,
                 const SessionSettings& settings, std::span<const core::Capsule> erodedCapsules) {
  nlohmann::json capsules = nlohmann::json::array();
  for (const core::Capsule& c : erodedCapsules) {
    capsules.push_back({c.a[0], c.a[1], c.a[2], c.b[0], c.b[1], c.b[2], c.radius});
  }
  const nlohmann::json j = {{"burr_radius_mm", settings.burrRadiusMm},
                            {"spinning", settings.spinning},
                            {"camera", settings.camera},
                            {"source", settings.source},
                            {"eroded_capsules_mm", capsules}};
  // A missing folder is reported as before ("cannot write session"), not as the writer's words.
  std::optional<core::StagedFile> staged;
  try {
    staged.emplace(file);
  } catch (const InputError&) {
    throw InputError(file.string() + ": cannot write session");
  }
  {
    std::ofstream out(staged->temp(), std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(file.string() + ": cannot write session");
    out << kMagic << "\n" << j.dump() << "\n";
    mesh.save(out);
    out.flush();
    if (!out) throw InputError(file.string() + ": cannot write session (disk full?)");
  }
  if (const std::error_code ec = staged->tryCommit()) {
    throw InputError(file.string() + ": cannot write session (" + ec.message() + ")");
  }
}

Session loadSession(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(file.string() + ": cannot open session");
  SessionSettings settings;
  std::vector<core::Capsule> capsules;
  std::string line;
  const std::streampos start = in.tellg();
  if (std::getline(in, line) && line == kMagic) {
    if (!std::getline(in, line)) throw InputError(file.string() + ": session has no settings");
    try {
      const auto j = nlohmann::json::parse(line);
      settings.burrRadiusMm = j.value("burr_radius_mm", settings.burrRadiusMm);
      settings.spinning = j.value("spinning", settings.spinning);
      settings.camera = j.value("camera", settings.camera);
      settings.source = j.value("source", settings.source);
      for (const auto& c : j.value("eroded_capsules_mm", nlohmann::json::array())) {
        const auto v = c.get<std::vector<double>>();
        const bool ok =
            v.size() == 7 &&
            std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); }) &&
            v[6] > 0.0;
        if (!ok) throw InputError(file.string() + ": session has a malformed eroded capsule");
        capsules.push_back({{v[0], v[1], v[2]}, {v[3], v[4], v[5]}, v[6]});
      }
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file.string() + ": session settings are not valid JSON");
    }
    if (!(settings.burrRadiusMm > 0.0 && settings.burrRadiusMm < 100.0))
      throw InputError(file.string() + ": session burr radius out of range");
  } else {
    in.clear();
    in.seekg(start);
  }
  const std::string what = file.string();
  return Session{core::HierarchicalMesh::load(in, what.c_str()), settings, std::move(capsules)};
}

SceneInput loadSceneInput(const std::string& input, const core::ErosionParams& params) {
  SceneInput result;
  if (input == "cube12") {
    core::TetMesh cube = core::makeCube12();
    core::validateAndOrient(cube, "cube12");
    result.mesh.emplace(std::move(cube), params);
    result.settings.source = "cube12";
    return result;
  }
  const std::filesystem::path file(input);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec))
    throw InputError(input + ": no such file (expected .vtu, .vtk, .vtp, " +
                     std::string(kSessionExtension) + " or cube12)");
  const std::string ext = core::lowerExtension(file);
  if (ext == ".vtu" || ext == ".vtk") {
    result.mesh.emplace(io::readTetMesh(file), params);
    result.settings.source = input;
    return result;
  }
  if (ext == ".vtp") {
    vtkNew<vtkXMLPolyDataReader> reader;
    if (!reader->CanReadFile(input.c_str()))
      throw InputError(input + ": not a VTK XML PolyData file");
    reader->SetFileName(input.c_str());
    reader->Update();
    vtkPolyData* pd = reader->GetOutput();
    if (pd == nullptr || pd->GetNumberOfPolys() == 0)
      throw InputError(input + ": the surface has no polygons");
    result.surface = vtkSmartPointer<vtkPolyData>::New();
    result.surface->DeepCopy(pd);
    result.settings.source = input;
    return result;
  }
  if (ext == kSessionExtension || startsWithMagic(file)) {
    Session s = loadSession(file);
    result.mesh.emplace(std::move(s.mesh));
    result.settings = std::move(s.settings);
    result.erodedCapsules = std::move(s.erodedCapsules);
    result.fromSession = true;
    return result;
  }
  throw InputError(input + ": unknown file type '" + ext + "' (expected .vtu, .vtk, .vtp, " +
                   std::string(kSessionExtension) + " or cube12)");
}

}  // namespace tetdrill::render
