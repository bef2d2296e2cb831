// SPDX-License-Identifier: AGPL-3.0-or-later
// The burr catalogue reader (burr.h). Strict: a malformed file, an unknown or missing key, a
// value of the wrong type, negative or out of range is one InputError naming the file and the
// field, so a typo in a catalogue never silently falls back to a default.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_folder.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/burr.h"

namespace tetdrill::haptics {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr const char* kFormat = "tetdrill-burrs 1";

void onlyKeys(const json& j, std::initializer_list<const char*> keys, const std::string& where) {
  for (const auto& item : j.items()) {
    // A named copy, not a structured binding: clang 14 (the fuzz preset) cannot capture those.
    const std::string& k = item.key();
    if (std::none_of(keys.begin(), keys.end(), [&](const char* a) { return k == a; })) {
      throw InputError(where + ": unknown key '" + k + "'");
    }
  }
}

/// A finite number in [lo, hi] (lo exclusive when `open`).
double number(const json& j, const char* key, const std::string& where, double lo, double hi,
              bool open) {
  if (!j.contains(key)) throw InputError(where + ": missing '" + key + "'");
  const json& v = j.at(key);
  if (!v.is_number()) throw InputError(where + ": '" + key + "' must be a number");
  const double x = v.get<double>();
  const bool low = open ? !(x > lo) : !(x >= lo);
  if (!std::isfinite(x) || low || x > hi) {
    std::ostringstream s;
    s << where << ": '" << key << "' is " << x << ", must be " << (open ? "> " : ">= ") << lo
      << " and <= " << hi;
    throw InputError(s.str());
  }
  return x;
}

std::string shortest(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

DrillTimbre parseSound(const json& j, const std::string& where) {
  if (!j.is_object()) throw InputError(where + ": must be an object");
  onlyKeys(j, {"harmonics", "noise", "pitch_drop"}, where);
  DrillTimbre t;
  if (!j.contains("harmonics")) throw InputError(where + ": missing 'harmonics'");
  const json& h = j.at("harmonics");
  if (!h.is_array() || h.empty() || h.size() > DrillTimbre::kMaxHarmonics) {
    throw InputError(where + ": 'harmonics' must be an array of 1.." +
                     std::to_string(DrillTimbre::kMaxHarmonics) + " amplitudes");
  }
  t.harmonics.fill(0.0);
  t.numHarmonics = h.size();
  for (std::size_t k = 0; k < h.size(); ++k) {
    if (!h[k].is_number() || !std::isfinite(h[k].get<double>()) || h[k].get<double>() < 0 ||
        h[k].get<double>() > 1) {
      throw InputError(where + ": harmonics[" + std::to_string(k) + "] must be a number in 0..1");
    }
    t.harmonics[k] = h[k].get<double>();
  }
  if (!(t.harmonics[0] > 0)) throw InputError(where + ": harmonics[0] must be > 0");
  t.noise = number(j, "noise", where, 0.0, 1.0, false);
  t.pitchDrop = number(j, "pitch_drop", where, 0.0, 0.9, false);
  return t;
}

}  // namespace

const char* burrTypeName(BurrType type) {
  return type == BurrType::kDiamond ? "diamond" : "cutting";
}

std::string Burr::id() const {
  return std::string(burrTypeName(type)) + ":" + shortest(diameterMm);
}

std::vector<Burr> parseBurrFamily(const std::string& jsonText, const std::string& what) {
  const json j = detail::parseJsonObject(jsonText, what);
  onlyKeys(j, {"format", "type", "notes", "burrs"}, what);
  if (!j.contains("format") || j.at("format") != kFormat) {
    throw InputError(what + ": 'format' must be \"" + kFormat + "\"");
  }
  if (j.contains("notes") && !j.at("notes").is_string()) {
    throw InputError(what + ": 'notes' must be a string");
  }
  if (!j.contains("type") || !j.at("type").is_string()) {
    throw InputError(what + ": missing 'type' (\"cutting\" or \"diamond\")");
  }
  const std::string type = j.at("type").get<std::string>();
  Burr proto;
  if (type == "cutting") {
    proto.type = BurrType::kCutting;
  } else if (type == "diamond") {
    proto.type = BurrType::kDiamond;
  } else {
    throw InputError(what + ": 'type' must be \"cutting\" or \"diamond\", not \"" + type + "\"");
  }
  if (!j.contains("burrs") || !j.at("burrs").is_array() || j.at("burrs").empty()) {
    throw InputError(what + ": 'burrs' must be a non-empty array");
  }
  std::vector<Burr> out;
  const json& list = j.at("burrs");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = what + ": burrs[" + std::to_string(i) + "]";
    const json& b = list[i];
    if (!b.is_object()) throw InputError(where + ": must be an object");
    onlyKeys(
        b, {"diameter_mm", "specific_energy_j_per_mm3", "friction", "stiffness_n_per_mm", "sound"},
        where);
    Burr burr = proto;
    burr.file = what;
    burr.diameterMm = number(b, "diameter_mm", where, 0.0, 10.0, true);
    burr.specificEnergyJPerMm3 = number(b, "specific_energy_j_per_mm3", where, 0.0, 100.0, true);
    burr.friction = number(b, "friction", where, 0.0, 2.0, false);
    burr.stiffnessNPerMm = number(b, "stiffness_n_per_mm", where, 0.0, 100.0, true);
    if (!b.contains("sound")) throw InputError(where + ": missing 'sound'");
    burr.sound = parseSound(b.at("sound"), where + ".sound");
    for (const Burr& o : out)
      if (o.diameterMm == burr.diameterMm) {
        throw InputError(where + ": diameter " + shortest(burr.diameterMm) + " mm is listed twice");
      }
    out.push_back(burr);
  }
  return out;
}

std::vector<Burr> loadBurrCatalogue(const std::string& folder) {
  std::vector<Burr> all;
  for (const fs::path& f : detail::jsonFilesIn(folder, "the burr catalogue")) {
    for (Burr& b : parseBurrFamily(detail::readJsonText(f, "the burr file"), f.string())) {
      for (const Burr& o : all)
        if (o.type == b.type && o.diameterMm == b.diameterMm) {
          throw InputError(f.string() + ": burr " + b.id() + " is also in " + o.file);
        }
      all.push_back(std::move(b));
    }
  }
  if (all.empty()) throw InputError(folder + ": no burrs (*.json) in the catalogue folder");
  return all;
}

const Burr& findBurr(const std::vector<Burr>& catalogue, const std::string& spec) {
  std::string known;
  for (const Burr& b : catalogue) known += (known.empty() ? "" : ", ") + b.id();
  const auto colon = spec.find(':');
  const std::string type = spec.substr(0, colon);
  if (colon == std::string::npos || (type != "cutting" && type != "diamond")) {
    throw InputError("burr: '" + spec + "' is not TYPE:DIAMETER (e.g. cutting:4; known: " + known +
                     ")");
  }
  const std::string d = spec.substr(colon + 1);
  char* end = nullptr;
  const double mm = std::strtod(d.c_str(), &end);
  if (d.empty() || end != d.c_str() + d.size() || !std::isfinite(mm)) {
    throw InputError("burr: '" + spec + "': the diameter '" + d +
                     "' is not a number (known: " + known + ")");
  }
  for (const Burr& b : catalogue)
    if (burrTypeName(b.type) == type && std::abs(b.diameterMm - mm) < 1e-9) return b;
  throw InputError("burr: unknown burr '" + spec + "' (known: " + known + ")");
}

std::string burrFolder(const std::string& given) {
  std::error_code ec;
  if (!given.empty()) {
    if (!fs::is_directory(given, ec)) throw InputError("burr folder: '" + given + "' not found");
    return given;
  }
  if (const char* env = std::getenv("TETDRILL_BURRS"); env != nullptr && *env != 0) return env;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "tetdrill" / "burrs";
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  for (const char* dir : {TETDRILL_BURRS_SOURCE_DIR, TETDRILL_BURRS_INSTALL_DIR})
    if (fs::is_directory(dir, ec)) return dir;
  return TETDRILL_BURRS_INSTALL_DIR;
}

}  // namespace tetdrill::haptics
