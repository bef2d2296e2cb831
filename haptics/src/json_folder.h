// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to haptics: the JSON files of a data folder (device profiles, pedal profiles, burr
// families) in name order, a file's text, and the text parsed; one-line InputErrors naming the
// folder or file.
#pragma once
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tetdrill/core/error.h"

namespace tetdrill::haptics::detail {

/// The *.json files directly in `folder`, sorted; `what` names them in the error ("device
/// profiles").
inline std::vector<std::filesystem::path> jsonFilesIn(const std::string& folder,
                                                      const std::string& what) {
  std::error_code ec;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(folder, ec))
    if (e.path().extension() == ".json") files.push_back(e.path());
  if (ec) throw InputError(folder + ": cannot list " + what + " (" + ec.message() + ")");
  std::sort(files.begin(), files.end());
  return files;
}

/// The whole text of `file`; `what` names it in the error ("the pedal profile").
inline std::string readJsonText(const std::filesystem::path& file, const std::string& what) {
  std::ifstream in(file);
  if (!in) throw InputError(file.string() + ": cannot open " + what);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// `jsonText` parsed, which must be a JSON object: InputError "WHAT: not valid JSON (why)", with
/// nlohmann's message less its "[json.exception...] " prefix, or "WHAT: must be a JSON object".
inline nlohmann::json parseJsonObject(const std::string& jsonText, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(jsonText);
  } catch (const nlohmann::json::exception& e) {
    std::string m = e.what();
    if (const auto p = m.find("] "); p != std::string::npos) m = m.substr(p + 2);
    throw InputError(what + ": not valid JSON (" + m + ")");
  }
  if (!j.is_object()) throw InputError(what + ": must be a JSON object");
  return j;
}

}  // namespace tetdrill::haptics::detail
