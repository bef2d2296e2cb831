// SPDX-License-Identifier: AGPL-3.0-or-later
// Foot pedals (pedal.h): profiles, report parsing, the scripted and the USB pedal.
#include "tetdrill/haptics/pedal.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "json_folder.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/device_factory.h"

namespace tetdrill::haptics {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string hexId(const json& j, const char* key, const std::string& what) {
  if (!j.contains(key) || !j.at(key).is_string()) {
    throw InputError(what + ": '" + key + "' must be a hex string (e.g. \"0c45\")");
  }
  return j.at(key).get<std::string>();
}

std::size_t index(const json& j, const char* key, std::size_t fallback, std::size_t hi,
                  const std::string& what) {
  if (!j.contains(key)) return fallback;
  const json& v = j.at(key);
  if (!v.is_number_unsigned() || v.get<std::uint64_t>() > hi) {
    throw InputError(what + ": '" + std::string(key) + "' must be an integer in 0.." +
                     std::to_string(hi));
  }
  return static_cast<std::size_t>(v.get<std::uint64_t>());
}

}  // namespace

PedalProfile parsePedalProfile(const std::string& jsonText, const std::string& what) {
  const json j = detail::parseJsonObject(jsonText, what);
  PedalProfile p;
  if (!j.contains("name") || !j.at("name").is_string()) {
    throw InputError(what + ": missing 'name'");
  }
  p.name = j.at("name").get<std::string>();
  const auto ids = parseVidPid(hexId(j, "vid", what) + ":" + hexId(j, "pid", what));
  p.vid = ids.first;
  p.pid = ids.second;
  if (!j.contains("pedal") || !j.at("pedal").is_object()) {
    throw InputError(what + ": missing 'pedal' (the report layout)");
  }
  const json& r = j.at("pedal");
  const std::string w = what + ": pedal";
  if (!r.contains("type") || !r.at("type").is_string()) throw InputError(w + ": missing 'type'");
  const std::string type = r.at("type").get<std::string>();
  p.reportId = static_cast<std::uint8_t>(index(r, "report_id", 0, 255, w));
  p.reportSize = index(r, "report_size", 8, 64, w);
  if (p.reportSize < 1) throw InputError(w + ": 'report_size' must be 1..64");
  if (type == "keys") {
    p.kind = PedalKind::kKeys;
    p.keyOffset = index(r, "key_offset", p.reportId > 0 ? 3 : 2, 63, w);
    p.keyCount = index(r, "key_count", 6, 63, w);
    if (p.keyCount < 1 || p.keyOffset + p.keyCount > p.reportSize) {
      throw InputError(w + ": key_offset + key_count must lie inside the report");
    }
    if (!r.contains("key_codes") || !r.at("key_codes").is_array() || r.at("key_codes").empty()) {
      throw InputError(w + ": 'key_codes' must be a non-empty array of HID usage codes");
    }
    for (const json& k : r.at("key_codes")) {
      if (!k.is_number_unsigned() || k.get<std::uint64_t>() == 0 || k.get<std::uint64_t>() > 255) {
        throw InputError(w + ": key codes must be integers in 1..255");
      }
      p.keyCodes.push_back(static_cast<std::uint8_t>(k.get<std::uint64_t>()));
    }
  } else if (type == "axis") {
    p.kind = PedalKind::kAxis;
    p.axisOffset = index(r, "axis_offset", p.reportId > 0 ? 1 : 0, 63, w);
    p.axisBytes = index(r, "axis_bytes", 2, 2, w);
    if (p.axisBytes < 1 || p.axisOffset + p.axisBytes > p.reportSize) {
      throw InputError(w +
                       ": the axis (axis_offset, axis_bytes 1 or 2) must lie inside the report");
    }
    if (!r.contains("min") || !r.contains("max") || !r.at("min").is_number() ||
        !r.at("max").is_number()) {
      throw InputError(w + ": 'min' and 'max' (raw axis values) are required");
    }
    p.axisMin = r.at("min").get<double>();
    p.axisMax = r.at("max").get<double>();
    if (!(p.axisMax != p.axisMin) || !std::isfinite(p.axisMin) || !std::isfinite(p.axisMax)) {
      throw InputError(w + ": 'min' and 'max' must differ");
    }
    if (r.contains("deadband")) {
      if (!r.at("deadband").is_number() || !(r.at("deadband").get<double>() >= 0) ||
          !(r.at("deadband").get<double>() < 1)) {
        throw InputError(w + ": 'deadband' must be in 0..1");
      }
      p.deadband = r.at("deadband").get<double>();
    }
  } else {
    throw InputError(w + ": 'type' must be \"keys\" or \"axis\", not \"" + type + "\"");
  }
  if (p.reportId > 0 && p.reportSize < 2) throw InputError(w + ": report too short for its id");
  return p;
}

std::vector<PedalProfile> loadPedalProfiles(const std::string& folder) {
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) return {};
  std::vector<PedalProfile> out;
  for (const fs::path& f : detail::jsonFilesIn(folder, "pedal profiles"))
    out.push_back(parsePedalProfile(detail::readJsonText(f, "the pedal profile"), f.string()));
  return out;
}

std::string pedalProfileFolder(const std::string& deviceProfiles) {
  return (fs::path(profileFolder(deviceProfiles)) / "pedals").string();
}

bool parsePedalReport(std::span<const std::uint8_t> report, const PedalProfile& p, double& level) {
  if (report.empty()) return false;
  if (p.reportId > 0 && report[0] != p.reportId) return false;
  if (p.kind == PedalKind::kKeys) {
    if (report.size() < p.keyOffset + p.keyCount) return false;
    bool down = false;
    for (std::size_t k = 0; k < p.keyCount; ++k) {
      const std::uint8_t code = report[p.keyOffset + k];
      if (code != 0 && std::find(p.keyCodes.begin(), p.keyCodes.end(), code) != p.keyCodes.end()) {
        down = true;
      }
    }
    level = down ? 1.0 : 0.0;
    return true;
  }
  if (report.size() < p.axisOffset + p.axisBytes) return false;
  double raw = report[p.axisOffset];
  if (p.axisBytes == 2) raw += 256.0 * report[p.axisOffset + 1];
  double v = std::clamp((raw - p.axisMin) / (p.axisMax - p.axisMin), 0.0, 1.0);
  if (v < p.deadband) v = 0.0;
  level = v;
  return true;
}

// ---- scripted ----------------------------------------------------------------------------------

ScriptedPedal::ScriptedPedal(std::vector<std::pair<double, double>> rows, std::string name)
    : rows_(std::move(rows)), name_(name.empty() ? "scripted pedal" : std::move(name)) {
  if (rows_.empty()) throw InputError("pedal script: no rows");
  for (std::size_t i = 0; i < rows_.size(); ++i) {
    const auto& [t, l] = rows_[i];
    if (!std::isfinite(t) || !(l >= 0.0 && l <= 1.0) || (i > 0 && !(t > rows_[i - 1].first))) {
      throw InputError("pedal script: row " + std::to_string(i + 1) +
                       ": t must increase and the level be in 0..1");
    }
  }
}

std::unique_ptr<ScriptedPedal> ScriptedPedal::fromFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the pedal script");
  std::vector<std::pair<double, double>> rows;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    if (rows.empty() && line.find_first_of("0123456789") != 0 && line.rfind('-', 0) != 0 &&
        line.rfind('.', 0) != 0) {
      continue;  // a header
    }
    const auto comma = line.find(',');
    const std::string where = path + ":" + std::to_string(n);
    if (comma == std::string::npos) throw InputError(where + ": expected t,level");
    char* e1 = nullptr;
    char* e2 = nullptr;
    const std::string a = line.substr(0, comma), b = line.substr(comma + 1);
    const double t = std::strtod(a.c_str(), &e1);
    const double l = std::strtod(b.c_str(), &e2);
    if (a.empty() || b.empty() || *e1 != 0 || *e2 != 0 || !std::isfinite(t)) {
      throw InputError(where + ": expected two numbers t,level");
    }
    if (!(l >= 0.0 && l <= 1.0)) throw InputError(where + ": the level must be in 0..1");
    if (!rows.empty() && !(t > rows.back().first)) {
      throw InputError(where + ": t must increase");
    }
    rows.emplace_back(t, l);
  }
  if (rows.empty()) throw InputError(path + ": the pedal script has no rows");
  return std::make_unique<ScriptedPedal>(std::move(rows), "scripted pedal " + path);
}

double ScriptedPedal::level(double t) noexcept {
  if (t <= rows_.front().first) return rows_.front().second;
  if (t >= rows_.back().first) return rows_.back().second;
  const auto it =
      std::upper_bound(rows_.begin(), rows_.end(), t,
                       [](double x, const std::pair<double, double>& r) { return x < r.first; });
  const auto& b = *it;
  const auto& a = *(it - 1);
  const double u = (t - a.first) / (b.first - a.first);
  return a.second + u * (b.second - a.second);
}

// ---- USB ---------------------------------------------------------------------------------------

HidPedal::HidPedal(std::unique_ptr<HidConnection> connection, PedalProfile profile)
    : conn_(std::move(connection)), profile_(std::move(profile)) {}

HidPedal::~HidPedal() { stop(); }

bool HidPedal::ioStep(int timeoutMs) {
  if (gone_ || !conn_) return false;
  std::array<std::uint8_t, 64> buf{};
  const int n = conn_->read(buf.data(), buf.size(), timeoutMs);
  if (n < 0) {
    gone_ = true;
    level_.store(0.0, std::memory_order_release);  // unplugged: the drill stops
    return false;
  }
  double l = level_.load(std::memory_order_relaxed);
  if (n > 0 && parsePedalReport({buf.data(), static_cast<std::size_t>(n)}, profile_, l)) {
    level_.store(l, std::memory_order_release);
  }
  return true;
}

void HidPedal::start() {
  if (io_.joinable()) return;
  stop_.store(false);
  io_ = std::thread([this] {
    while (!stop_.load(std::memory_order_acquire)) {
      if (!ioStep(10)) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
}

void HidPedal::stop() {
  stop_.store(true, std::memory_order_release);
  if (io_.joinable()) io_.join();
}

std::unique_ptr<PedalSource> makePedal(const std::string& spec, const std::string& deviceProfiles,
                                       std::unique_ptr<HidTransport> transport) {
  if (spec.rfind("scripted:", 0) == 0) {
    const std::string file = spec.substr(9);
    std::error_code ec;
    if (file.empty() || !fs::is_regular_file(file, ec)) {
      throw InputError("pedal: script '" + file + "' not found");
    }
    return ScriptedPedal::fromFile(file);
  }
  if (spec != "hid" && spec.rfind("hid:", 0) != 0) {
    throw InputError("pedal: unknown pedal '" + spec +
                     "' (use scripted:PATH.csv, hid or hid:VID:PID)");
  }
  std::optional<std::pair<std::uint16_t, std::uint16_t>> want;
  if (spec.size() > 4) {
    try {
      want = parseVidPid(spec.substr(4));
    } catch (const InputError&) {
      throw InputError("pedal: '" + spec.substr(4) + "' is not VID:PID (hex, e.g. 0c45:7403)");
    }
  }
  const std::string folder = pedalProfileFolder(deviceProfiles);
  const std::vector<PedalProfile> profiles = loadPedalProfiles(folder);
  if (want && std::none_of(profiles.begin(), profiles.end(), [&](const PedalProfile& p) {
        return p.vid == want->first && p.pid == want->second;
      })) {
    throw InputError("pedal: no pedal profile for " + spec.substr(4) + " in " + folder);
  }
  if (profiles.empty()) throw InputError("pedal: no pedal profiles in " + folder);
  const std::string which = want ? spec.substr(4) + " " : std::string();
  std::vector<HidDeviceInfo> connected;
  try {
    if (!transport) transport = makeHidapiTransport();
    connected = transport->enumerate();
  } catch (const ProcessingError& e) {  // no HID subsystem: no pedal either
    throw InputError("pedal: no foot pedal " + which + "connected (" + e.what() + ")");
  }
  for (const HidDeviceInfo& info : connected) {
    if (want && (info.vid != want->first || info.pid != want->second)) continue;
    const auto p = std::find_if(profiles.begin(), profiles.end(), [&](const PedalProfile& pr) {
      return pr.vid == info.vid && pr.pid == info.pid;
    });
    if (p == profiles.end()) continue;
    auto conn = transport->open(info);
    if (!conn) {
      throw InputError("pedal: " + p->name +
                       " found but it could not be opened (permissions? "
                       "see packaging/60-tetdrill-haptics.rules)");
    }
    return std::make_unique<HidPedal>(std::move(conn), *p);
  }
  throw InputError("pedal: no foot pedal " + which + "connected");
}

}  // namespace tetdrill::haptics
