// SPDX-License-Identifier: AGPL-3.0-or-later
// bench_mesh --carve: the carved bone (io/ct_carve.h) instead of the mesh, measured the same way.
#pragma once
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "tetdrill/io/ct_carve.h"

namespace tetdrill::bench {

/// Carves `labels` of `ct` at `thresholdHu`, fills `j` with the root mesh's numbers, the
/// hierarchy's, the seconds and (fidelity) the measure of the visible surface and the remaining
/// volume against the CT. `saveSession` (may be empty): the hierarchy is written there
/// (HierarchicalMesh::save). drillSteps > 0: afterwards, that many steps of a 2 mm burr in strokes
/// of 10 steps (0.4 radius apart, as mouse drilling), each from outside a visible triangle along
/// its inward normal (the triangles spread over the surface): erosion time per step (all, and the
/// steps that cut) and the time to walk the changed render cells' visible triangles (what a
/// renderer re-extracts), median and p95.
void benchCarve(const io::CtVolume& ct, const io::LabelMap& labels, double thresholdHu,
                const io::CarveBoneParams& params, bool fidelity,
                const std::filesystem::path& saveSession, nlohmann::json& j, int drillSteps = 0);

/// Parses --detail / --rule values; false when unknown.
bool parseDetail(const std::string& s, io::CarveDetail& out);
bool parseRule(const std::string& s, core::CarveRule& out);

}  // namespace tetdrill::bench
