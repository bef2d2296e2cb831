// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/recorded_mesh.h"

#include <cmath>
#include <sstream>
#include <system_error>

#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/mesh_files.h"

namespace tetdrill::render {

namespace fs = std::filesystem;

std::string recordedNumber(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

fs::path resolveRecorded(const std::string& name, const fs::path& rec) {
  const fs::path p(name);
  std::error_code ec;
  if (name == "cube12" || p.is_absolute() || fs::exists(p, ec)) return p;
  const fs::path beside = rec.parent_path() / p;
  if (fs::exists(beside, ec)) return beside;
  return p;
}

core::ErosionParams recordedParams(const core::RecordingHeader& header) {
  core::ErosionParams p;
  p.dMax = header.dMax;
  p.aMin = header.aMinMm2;
  return p;
}

core::HierarchicalMesh loadRecordedMesh(const fs::path& rec, const core::RecordingHeader& h,
                                        const std::string& overrideMesh) {
  const std::string where = rec.string() + ": ";
  core::TetMesh mesh;
  const std::string name = overrideMesh.empty() ? h.mesh : overrideMesh;
  if (name.empty()) throw InputError(where + "the recording names no mesh (give --mesh FILE)");
  if (name == "cube12") {
    mesh = core::makeCube12(10.0);
    core::validateAndOrient(mesh, "cube12");
  } else {
    const fs::path file = overrideMesh.empty() ? resolveRecorded(name, rec) : fs::path(name);
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) {
      throw InputError(overrideMesh.empty() ? where + "mesh '" + name +
                                                  "' named in the recording not found (give "
                                                  "--mesh FILE)"
                                            : "--mesh: '" + name + "' not found");
    }
    const std::string ext = core::lowerExtension(file.string());
    if (ext != ".vtu" && ext != ".vtk") {
      throw InputError(where + "mesh '" + file.string() + "' is not a .vtu or .vtk file");
    }
    mesh = io::readTetMesh(file.string());
  }
  core::HierarchicalMesh hm(std::move(mesh), recordedParams(h));
  const double v = hm.initialVolumeMm3();
  if (hm.rootMesh().numTets() != h.meshRootTets ||
      std::abs(v - h.meshVolumeMm3) > 1e-9 * std::max(1.0, std::abs(h.meshVolumeMm3))) {
    throw InputError(where + "mesh '" + name + "' has " + std::to_string(hm.rootMesh().numTets()) +
                     " root tets and " + recordedNumber(v) + " mm3, the recording was made on " +
                     std::to_string(h.meshRootTets) + " root tets and " +
                     recordedNumber(h.meshVolumeMm3) + " mm3 (another mesh)");
  }
  return hm;
}

}  // namespace tetdrill::render
