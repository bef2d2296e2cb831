// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/recorded_mesh.h"

#include <cmath>
#include <system_error>

#include "tetdrill/core/error.h"
#include "tetdrill/io/mesh_files.h"

namespace tetdrill::render {

std::filesystem::path resolveRecorded(const std::string& name, const std::filesystem::path& rec) {
  const std::filesystem::path given(name);
  std::error_code ec;
  if (name == "cube12" || given.is_absolute() || std::filesystem::exists(given, ec)) return given;
  const std::filesystem::path beside = rec.parent_path() / given;
  if (std::filesystem::exists(beside, ec)) return beside;
  return given;
}

core::ErosionParams recordedParams(const core::RecordingHeader& header) {
  core::ErosionParams p;
  p.dMax = header.dMax;
  p.aMin = header.aMinMm2;
  return p;
}

core::HierarchicalMesh loadRecordedMesh(const std::filesystem::path& rec,
                                        const core::RecordingHeader& header,
                                        const std::string& overrideMesh) {
  const std::string name = overrideMesh.empty() ? header.mesh : overrideMesh;
  if (name.empty()) throw InputError(rec.string() + ": the recording names no mesh");
  const std::filesystem::path file = resolveRecorded(name, rec);
  std::error_code ec;
  if (name != "cube12" && !std::filesystem::exists(file, ec))
    throw InputError(rec.string() + ": its mesh '" + name +
                     "' was not found (beside the recording or from here)");
  core::TetMesh roots = name == "cube12" ? core::makeCube12() : io::readTetMesh(file);
  core::HierarchicalMesh mesh(std::move(roots), recordedParams(header));
  const double volume = mesh.initialVolumeMm3();
  const double tolerance = 1e-9 * std::max(1.0, std::abs(header.meshVolumeMm3));
  if (mesh.rootMesh().numTets() != header.meshRootTets ||
      std::abs(volume - header.meshVolumeMm3) > tolerance) {
    throw InputError(rec.string() + ": mesh '" + file.string() + "' has " +
                     std::to_string(mesh.rootMesh().numTets()) + " root tets and " +
                     std::to_string(volume) + " mm^3, the recording was made on " +
                     std::to_string(header.meshRootTets) + " root tets and " +
                     std::to_string(header.meshVolumeMm3) + " mm^3 (not the same mesh)");
  }
  return mesh;
}

}  // namespace tetdrill::render
