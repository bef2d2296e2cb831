// SPDX-License-Identifier: AGPL-3.0-or-later
// The mesh a session recording (core/recording.h, `.tdrec`) names, found and checked against
// the recording's identity of it (root-tet count and volume), with the recorded erosion
// parameters. Shared by `tetdrill replay`/`report` and the GUI's replay.
#pragma once
#include <filesystem>
#include <string>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/recording.h"

namespace tetdrill::render {

/// A path as named in a recording: as given when it exists (or is absolute, or "cube12"), else
/// relative to the recording's folder when it exists there, else as given.
std::filesystem::path resolveRecorded(const std::string& name, const std::filesystem::path& rec);

/// A recorded number as text, 17 significant digits (it reads back to the same double): for
/// messages and for options taken from a recording's header.
std::string recordedNumber(double v);

/// The erosion parameters a recording was made with.
core::ErosionParams recordedParams(const core::RecordingHeader& header);

/// The undrilled mesh the recording names (or `overrideMesh` when not empty), with the recorded
/// erosion parameters. InputError (one line naming the recording) when it is missing, not a
/// mesh, or its root-tet count or volume differ from the header's.
core::HierarchicalMesh loadRecordedMesh(const std::filesystem::path& rec,
                                        const core::RecordingHeader& header,
                                        const std::string& overrideMesh = {});

}  // namespace tetdrill::render
