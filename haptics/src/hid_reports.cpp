// SPDX-License-Identifier: AGPL-3.0-or-later
// Device profiles and the pure HID report parsing/encoding functions.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "json_folder.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/hid.h"

namespace tetdrill::haptics {
namespace {

std::uint16_t parseHex16(const std::string& s, const std::string& what) {
  std::string t = s;
  if (t.rfind("0x", 0) == 0 || t.rfind("0X", 0) == 0) t = t.substr(2);
  if (t.empty() || t.size() > 4 ||
      t.find_first_not_of("0123456789abcdefABCDEF") != std::string::npos) {
    throw InputError(what + ": '" + s + "' is not a 16-bit hex number");
  }
  return static_cast<std::uint16_t>(std::stoul(t, nullptr, 16));
}

std::uint16_t idField(const nlohmann::json& j, const char* key, const std::string& what) {
  if (!j.contains(key)) throw InputError(what + ": missing '" + key + "'");
  const auto& v = j.at(key);
  if (v.is_string()) return parseHex16(v.get<std::string>(), what + ": " + key);
  if (v.is_number_unsigned() && v.get<std::uint64_t>() <= 0xFFFF) {
    return static_cast<std::uint16_t>(v.get<std::uint64_t>());
  }
  throw InputError(what + ": '" + key + "' must be a hex string or a 16-bit number");
}

template <typename T>
T get(const nlohmann::json& j, const char* key, T fallback) {
  return j.contains(key) ? j.at(key).get<T>() : fallback;
}

/// A JSON integer (not 1.5, not "1") in lo..hi, or an InputError naming the field. nlohmann's
/// get<small integer>() silently wraps, and from an out-of-range float it is undefined behaviour.
std::int64_t integer(const nlohmann::json& v, const std::string& name, std::int64_t lo,
                     std::int64_t hi, const std::string& what) {
  bool ok = false;
  std::int64_t x = 0;
  if (v.is_number_unsigned()) {
    const auto u = v.get<std::uint64_t>();
    ok = u <= static_cast<std::uint64_t>(hi);
    if (ok) x = static_cast<std::int64_t>(u);
  } else if (v.is_number_integer()) {
    x = v.get<std::int64_t>();
    ok = true;
  }
  if (!ok || x < lo || x > hi) {
    throw InputError(what + ": " + name + " must be an integer in " + std::to_string(lo) + ".." +
                     std::to_string(hi));
  }
  return x;
}

/// An optional integer field of section `sec` ("input", "force").
template <typename T>
T integerField(const nlohmann::json& j, const char* sec, const char* key, T fallback,
               std::int64_t lo, std::int64_t hi, const std::string& what) {
  if (!j.contains(key)) return fallback;
  return static_cast<T>(integer(j.at(key), std::string(sec) + "." + key, lo, hi, what));
}

/// Three integers in lo..hi (axis maps, report offsets).
std::array<int, 3> integerTriple(const nlohmann::json& v, const std::string& name, int lo, int hi,
                                 const std::string& what) {
  if (!v.is_array() || v.size() != 3) {
    throw InputError(what + ": " + name + " must be an array of 3 integers");
  }
  std::array<int, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) out[i] = static_cast<int>(integer(v[i], name, lo, hi, what));
  return out;
}

void putI16(HidReport& r, std::size_t offset, std::int32_t v) {
  const auto c = static_cast<std::int16_t>(std::clamp<std::int32_t>(v, -32768, 32767));
  const auto u = static_cast<std::uint16_t>(c);
  r.bytes[offset] = static_cast<std::uint8_t>(u & 0xFF);
  r.bytes[offset + 1] = static_cast<std::uint8_t>(u >> 8);
}

std::int16_t getI16(std::span<const std::uint8_t> b, std::size_t offset) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(b[offset]) |
                                   (static_cast<std::uint16_t>(b[offset + 1]) << 8));
}

/// Scales a force so that its magnitude is at most the limit (direction kept).
Vec3 clampForce(const Vec3& f, double limit) {
  const double m = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  if (!std::isfinite(m)) return {0.0, 0.0, 0.0};
  if (m <= limit || m == 0.0) return f;
  const double s = limit / m;
  return {f[0] * s, f[1] * s, f[2] * s};
}

}  // namespace

DeviceProfile parseDeviceProfile(const std::string& jsonText, const std::string& what) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(jsonText);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": not valid JSON (" + std::string(e.what()) + ")");
  }
  DeviceProfile p;
  try {
    p.name = j.at("name").get<std::string>();
    p.vid = idField(j, "vid", what);
    p.pid = idField(j, "pid", what);
    const auto& in = j.contains("input") ? j.at("input") : nlohmann::json::object();
    const std::string layout = get<std::string>(in, "layout", "split");
    if (layout == "split") {
      p.layout = ReportLayout::kSplit;
    } else if (layout == "single") {
      p.layout = ReportLayout::kSingle;
    } else {
      throw InputError(what + ": input.layout must be 'split' or 'single', not '" + layout + "'");
    }
    p.translationReport =
        integerField<std::uint8_t>(in, "input", "translation_report", 1, 0, 255, what);
    p.rotationReport = integerField<std::uint8_t>(in, "input", "rotation_report", 2, 0, 255, what);
    p.buttonsReport = integerField<std::uint8_t>(in, "input", "buttons_report", 3, 0, 255, what);
    p.axisFullScale = get<double>(in, "full_scale", 350.0);
    if (!(p.axisFullScale > 0)) throw InputError(what + ": input.full_scale must be positive");
    if (in.contains("axis_map")) {
      p.axisMap = integerTriple(in.at("axis_map"), "input.axis_map", 0, 2, what);
    }
    if (in.contains("axis_sign")) p.axisSign = in.at("axis_sign").get<std::array<double, 3>>();
    const std::string mode = get<std::string>(in, "mode", "rate");
    if (mode == "rate") {
      p.mode = DriveMode::kRate;
    } else if (mode == "position") {
      p.mode = DriveMode::kPosition;
    } else {
      throw InputError(what + ": input.mode must be 'rate' or 'position', not '" + mode + "'");
    }
    p.rateMmPerS = get<double>(in, "rate_mm_per_s", 40.0);
    p.rangeMm = get<double>(in, "range_mm", 20.0);
    p.deadband = get<double>(in, "deadband", 0.02);
    p.dof = integerField<int>(in, "input", "dof", 6, 0, 255, what);
    if (p.dof != 3 && p.dof != 6) throw InputError(what + ": input.dof must be 3 or 6");
    p.rotationRangeDeg = get<double>(in, "rotation_range_deg", 45.0);
    p.rotationRateDegPerS = get<double>(in, "rotation_rate_deg_per_s", 90.0);
    if (!(p.rotationRangeDeg >= 0.0 && p.rotationRangeDeg <= 180.0)) {
      throw InputError(what + ": input.rotation_range_deg must be 0..180");
    }
    if (!(p.rotationRateDegPerS >= 0.0 && p.rotationRateDegPerS <= 3600.0)) {
      throw InputError(what + ": input.rotation_rate_deg_per_s must be 0..3600");
    }
    if (j.contains("force") && !j.at("force").is_null()) {
      const auto& f = j.at("force");
      const std::string type = f.at("type").get<std::string>();
      p.forceLimitN = f.at("limit_n").get<double>();
      if (!(p.forceLimitN > 0) || !std::isfinite(p.forceLimitN)) {
        throw InputError(what + ": force.limit_n must be positive");
      }
      p.countsPerN = get<double>(f, "counts_per_n", 1000.0);
      if (!(p.countsPerN > 0)) throw InputError(what + ": force.counts_per_n must be positive");
      if (type == "axes") {
        p.force = ForceOutputKind::kAxes;
        p.forceReport =
            static_cast<std::uint8_t>(integer(f.at("report_id"), "force.report_id", 0, 255, what));
        p.forceReportSize = integerField<std::size_t>(f, "force", "report_size", 8, 2, 64, what);
        if (f.contains("axis_offsets")) {
          p.forceAxisOffset =
              integerTriple(f.at("axis_offsets"), "force.axis_offsets", 1, 62, what);
        }
        for (int o : p.forceAxisOffset)
          if (o < 1 || static_cast<std::size_t>(o) + 2 > p.forceReportSize) {
            throw InputError(what + ": force.axis_offsets must lie inside the report");
          }
      } else if (type == "pid_constant_force") {
        p.force = ForceOutputKind::kPidConstantForce;
        p.pidSetEffectReport =
            integerField<std::uint8_t>(f, "force", "set_effect_report", 1, 0, 255, what);
        p.pidSetConstantForceReport =
            integerField<std::uint8_t>(f, "force", "set_constant_force_report", 5, 0, 255, what);
        p.pidEffectOperationReport =
            integerField<std::uint8_t>(f, "force", "effect_operation_report", 10, 0, 255, what);
        p.pidEffectBlockIndex =
            integerField<std::uint8_t>(f, "force", "effect_block_index", 1, 0, 255, what);
        p.pidMagnitudeMax =
            integerField<std::int32_t>(f, "force", "magnitude_max", 10000, 1, 32767, what);
      } else {
        throw InputError(what + ": force.type must be 'axes' or 'pid_constant_force', not '" +
                         type + "'");
      }
    }
  } catch (const nlohmann::json::exception& e) {
    throw InputError(what + ": " + std::string(e.what()));
  }
  return p;
}

DeviceProfile loadDeviceProfile(const std::string& jsonPath) {
  return parseDeviceProfile(detail::readJsonText(jsonPath, "the device profile"), jsonPath);
}

std::vector<DeviceProfile> loadDeviceProfiles(const std::string& folder) {
  std::vector<DeviceProfile> out;
  for (const auto& f : detail::jsonFilesIn(folder, "device profiles"))
    out.push_back(loadDeviceProfile(f.string()));
  return out;
}

std::string defaultDeviceProfileFolder() {
  std::error_code ec;
  for (const char* dir : {TETDRILL_PROFILES_SOURCE_DIR, TETDRILL_PROFILES_INSTALL_DIR})
    if (std::filesystem::is_directory(dir, ec)) return dir;
  return TETDRILL_PROFILES_INSTALL_DIR;
}

std::pair<std::uint16_t, std::uint16_t> parseVidPid(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) {
    throw InputError("device: '" + text + "' is not VID:PID (hex, e.g. 256f:c635)");
  }
  return {parseHex16(text.substr(0, colon), "device VID"),
          parseHex16(text.substr(colon + 1), "device PID")};
}

unsigned parseSixDofReport(std::span<const std::uint8_t> report, const DeviceProfile& profile,
                           SixDofState& state) {
  if (report.empty()) return kNothing;
  const std::uint8_t id = report[0];
  if (profile.layout == ReportLayout::kSingle && id == profile.translationReport) {
    if (report.size() < 13) return kNothing;
    for (int k = 0; k < 3; ++k) {
      state.translation[k] = getI16(report, 1 + 2 * k);
      state.rotation[k] = getI16(report, 7 + 2 * k);
    }
    return kTranslation | kRotation;
  }
  if (profile.layout == ReportLayout::kSplit && id == profile.translationReport) {
    if (report.size() < 7) return kNothing;
    for (int k = 0; k < 3; ++k) state.translation[k] = getI16(report, 1 + 2 * k);
    return kTranslation;
  }
  if (profile.layout == ReportLayout::kSplit && id == profile.rotationReport) {
    if (report.size() < 7) return kNothing;
    for (int k = 0; k < 3; ++k) state.rotation[k] = getI16(report, 1 + 2 * k);
    return kRotation;
  }
  if (id == profile.buttonsReport) {
    if (report.size() < 2) return kNothing;
    std::uint32_t b = 0;
    for (std::size_t k = 1; k < std::min<std::size_t>(report.size(), 5); ++k) {
      b |= static_cast<std::uint32_t>(report[k]) << (8 * (k - 1));
    }
    state.buttons = b;
    return kButtons;
  }
  return kNothing;
}

Vec3 deflection(const SixDofState& state, const DeviceProfile& profile) {
  Vec3 d{};
  for (int k = 0; k < 3; ++k) {
    double v = state.translation[profile.axisMap[k]] / profile.axisFullScale;
    v = std::clamp(v, -1.0, 1.0);
    if (std::abs(v) < profile.deadband) v = 0.0;
    d[k] = v * profile.axisSign[k];
  }
  return d;
}

Vec3 rotationDeflection(const SixDofState& state, const DeviceProfile& profile) {
  Vec3 r{};
  if (profile.dof != 6) return r;
  // Determinant of the signed permutation: the permutation's parity times the signs.
  const std::array<int, 3>& m = profile.axisMap;
  const bool permutation = m[0] != m[1] && m[1] != m[2] && m[0] != m[2];
  if (!permutation) return r;  // two mesh axes fed by one device axis: no rotation defined
  int inversions = 0;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j) inversions += m[i] > m[j] ? 1 : 0;
  double det = inversions % 2 == 0 ? 1.0 : -1.0;
  for (double s : profile.axisSign) det *= s < 0.0 ? -1.0 : 1.0;
  for (int k = 0; k < 3; ++k) {
    double v = state.rotation[m[k]] / profile.axisFullScale;
    v = std::clamp(v, -1.0, 1.0);
    if (std::abs(v) < profile.deadband) v = 0.0;
    r[k] = v * profile.axisSign[k] * det;
  }
  return r;
}

Vec3 rotateAxis(const Vec3& axis, const Vec3& rotationRad) {
  const double angle = std::sqrt(rotationRad[0] * rotationRad[0] + rotationRad[1] * rotationRad[1] +
                                 rotationRad[2] * rotationRad[2]);
  Vec3 out = axis;
  if (angle > 1e-15 && std::isfinite(angle)) {
    const Vec3 k{rotationRad[0] / angle, rotationRad[1] / angle, rotationRad[2] / angle};
    const double c = std::cos(angle), s = std::sin(angle);
    const double kv = k[0] * axis[0] + k[1] * axis[1] + k[2] * axis[2];
    const Vec3 kxv{k[1] * axis[2] - k[2] * axis[1], k[2] * axis[0] - k[0] * axis[2],
                   k[0] * axis[1] - k[1] * axis[0]};
    for (int d = 0; d < 3; ++d) out[d] = axis[d] * c + kxv[d] * s + k[d] * kv * (1.0 - c);
  }
  const double n = std::sqrt(out[0] * out[0] + out[1] * out[1] + out[2] * out[2]);
  if (!(n > 1e-12) || !std::isfinite(n)) return axis;
  for (double& v : out) v /= n;
  return out;
}

HidReport encodeAxesForce(const DeviceProfile& profile, const Vec3& forceN) {
  HidReport r;
  r.size = profile.forceReportSize;
  r.bytes[0] = profile.forceReport;
  const Vec3 f = clampForce(forceN, profile.forceLimitN);
  for (int k = 0; k < 3; ++k) {
    putI16(r, static_cast<std::size_t>(profile.forceAxisOffset[k]),
           static_cast<std::int32_t>(std::lround(f[k] * profile.countsPerN)));
  }
  return r;
}

std::array<HidReport, 2> encodePidConstantForce(const DeviceProfile& profile, const Vec3& forceN) {
  const Vec3 planar = clampForce({forceN[0], forceN[1], 0.0}, profile.forceLimitN);
  const double mag = std::sqrt(planar[0] * planar[0] + planar[1] * planar[1]);
  // Polar angle of the force, 0 = +y (PID direction 0 points "north"), clockwise, 256 steps.
  double angle = mag > 0 ? std::atan2(planar[0], planar[1]) : 0.0;
  if (angle < 0) angle += 2.0 * std::numbers::pi;
  const auto dir = static_cast<std::uint8_t>(
      static_cast<int>(std::lround(angle / (2.0 * std::numbers::pi) * 256.0)) & 0xFF);
  std::array<HidReport, 2> out{};
  HidReport& se = out[0];
  se.size = 14;
  se.bytes[0] = profile.pidSetEffectReport;
  se.bytes[1] = profile.pidEffectBlockIndex;
  se.bytes[2] = 1;                         // effect type: constant force
  se.bytes[3] = 0xFF, se.bytes[4] = 0xFF;  // duration: infinite
  se.bytes[5] = 0, se.bytes[6] = 0;        // trigger repeat interval
  se.bytes[7] = 0, se.bytes[8] = 0;        // sample period: default
  se.bytes[9] = 0xFF;                      // gain: full
  se.bytes[10] = 0xFF;                     // trigger button: none
  se.bytes[11] = 0x03;                     // axes enable: x and y
  se.bytes[12] = dir;                      // direction (polar)
  se.bytes[13] = 0;
  HidReport& cf = out[1];
  cf.size = 4;
  cf.bytes[0] = profile.pidSetConstantForceReport;
  cf.bytes[1] = profile.pidEffectBlockIndex;
  const double counts =
      std::min(mag * profile.countsPerN, static_cast<double>(profile.pidMagnitudeMax));
  putI16(cf, 2, static_cast<std::int32_t>(std::lround(counts)));
  return out;
}

HidReport encodePidEffectOperation(const DeviceProfile& profile, bool start) {
  HidReport r;
  r.size = 4;
  r.bytes[0] = profile.pidEffectOperationReport;
  r.bytes[1] = profile.pidEffectBlockIndex;
  r.bytes[2] = start ? 1 : 3;     // 1 = start, 3 = stop
  r.bytes[3] = start ? 0xFF : 0;  // loop count: infinite
  return r;
}

}  // namespace tetdrill::haptics
