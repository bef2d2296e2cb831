// SPDX-License-Identifier: AGPL-3.0-or-later
// Session files (a drilled mesh plus the GUI's settings) and loading whatever `tetdrill render`
// and tetdrill-gui are given: a tet mesh, a surface, a session or the paper's cube.
#pragma once
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::render {

/// Settings saved with a session. Defaults are the GUI's start-up values.
struct SessionSettings {
  double burrRadiusMm = 1.5;   ///< burr radius
  bool spinning = true;        ///< burr spinning (drilling enabled)
  std::string camera = "iso";  ///< camera preset shown when opened
  std::string source;          ///< the file (or "cube12") the mesh came from, for the title bar
};

/// A session: the hierarchical mesh in its drilled state, the settings and the capsules that
/// eroded it (mm, mesh frame), which shade the cuts when the session is shown again
/// (BoneScene::addErodedCapsule).
struct Session {
  core::HierarchicalMesh mesh;
  SessionSettings settings;
  std::vector<core::Capsule> erodedCapsules;
};

/// File extension of sessions written by saveSession.
inline constexpr const char* kSessionExtension = ".tdsession";

/// Writes `TETDRILL-SESSION 1`, a JSON line of settings (with "eroded_capsules_mm": one
/// [ax, ay, az, bx, by, bz, radius] per capsule), then HierarchicalMesh::save's bytes, through a
/// temporary file and a rename. Throws InputError when the file cannot be written.
void saveSession(const std::filesystem::path& file, const core::HierarchicalMesh& mesh,
                 const SessionSettings& settings,
                 std::span<const core::Capsule> erodedCapsules = {});

/// Reads a file written by saveSession, or a bare HierarchicalMesh::save stream (as the CLI may
/// write). Throws InputError naming the file on anything else.
Session loadSession(const std::filesystem::path& file);

/// What a viewer was given: either a mesh to drill or a fixed surface.
struct SceneInput {
  std::optional<core::HierarchicalMesh> mesh;  ///< .vtu/.vtk, session, cube12
  vtkSmartPointer<vtkPolyData> surface;        ///< .vtp
  SessionSettings settings;                    ///< from a session, defaults otherwise
  bool fromSession = false;                    ///< true when `settings` came from a session
  std::vector<core::Capsule> erodedCapsules;   ///< from a session (see Session)
};

/// Opens INPUT: "cube12" (the paper's 10 mm cube, §4), .vtu/.vtk (io::readTetMesh), .vtp (a
/// surface) or a session (.tdsession, or any file that starts like one). Throws InputError on a
/// missing, unknown or corrupt file.
SceneInput loadSceneInput(const std::string& input, const core::ErosionParams& params = {});

}  // namespace tetdrill::render
