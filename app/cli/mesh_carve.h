// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill mesh --carve` (issue 11): the carved bone (io/ct_carve.h) written as a session that
// tetdrill-gui, `tetdrill render` and tetdrill-render-bench open (render::loadSession).
#pragma once
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "tetdrill/io/ct_carve.h"

namespace tetdrill::cli {

/// Parses --detail (fine|normal|coarse); InputError naming the option otherwise.
io::CarveDetail parseCarveDetail(const std::string& text);

/// Carves `labels` of `ct` at `thresholdHu` and writes the session `out` (.tdsession) and, when
/// `statsFile` is not empty, the numbers (added to `stats`), both staged and renamed at the end.
/// `source` names the input in the session's settings. Throws what carveBone throws.
void writeCarvedBone(const io::CtVolume& ct, const io::LabelMap& labels, double thresholdHu,
                     io::CarveDetail detail, const std::filesystem::path& out,
                     const std::filesystem::path& statsFile, const std::string& source,
                     nlohmann::json stats, const std::function<void(const std::string&)>& report);

}  // namespace tetdrill::cli
