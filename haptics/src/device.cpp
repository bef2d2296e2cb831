// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/device.h"

#include <charconv>
#include <cmath>
#include <fstream>

#include "tetdrill/core/csv.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::haptics {

// ---- VirtualDevice ------------------------------------------------------------------------------

void VirtualDevice::setPose(const Vec3& position, const Vec3& axis, std::uint32_t buttons) {
  pose_.write(Pose{position, axis, buttons});
}

bool VirtualDevice::poll(double t, DeviceSample& out) {
  const bool connected = connected_.load(std::memory_order_acquire);
  if (!connected) {
    if (wasConnected_) lost_.fetch_add(1, std::memory_order_relaxed);
    wasConnected_ = false;
    return false;
  }
  wasConnected_ = true;
  const Pose& p = pose_.read();
  out.t = t;
  out.position = p.position;
  out.axis = p.axis;
  out.buttons = p.buttons;
  return true;
}

void VirtualDevice::sendForce(double t, const Vec3& forceN) { force_.write(forceN); }

// ---- ScriptedDevice -----------------------------------------------------------------------------

namespace {

bool parseDouble(const std::string& s, double& v) {
  if (s.empty()) return false;
  const char* b = s.data();
  const char* e = s.data() + s.size();
  if (*b == '+') ++b;
  auto [p, ec] = std::from_chars(b, e, v);
  return ec == std::errc() && p == e;
}

[[noreturn]] void fail(const std::string& file, std::size_t line, const std::string& what) {
  throw InputError(file + ":" + std::to_string(line) + ": " + what);
}

}  // namespace

Vec3 shaftAxisOfRotation(double w, double x, double y, double z) {
  return core::shaftAxisOfRotation(w, x, y, z);  // shared with tool paths (core/tool_path.h)
}

std::vector<DeviceSample> readDeviceCsv(const std::string& csvPath) {
  std::ifstream in(csvPath);
  if (!in) throw InputError(csvPath + ": cannot open the device script");
  // Column indices: t x y z dx dy dz buttons qw qx qy qz (-1: absent).
  std::array<int, 12> col{-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1};
  static const std::array<const char*, 12> kNames{"t",  "x",       "y",  "z",  "dx", "dy",
                                                  "dz", "buttons", "qw", "qx", "qy", "qz"};
  bool haveLayout = false;
  std::size_t expectCols = 0;  // headerless: fixed number of columns
  std::vector<DeviceSample> rows;
  std::size_t lineNo = 0;
  core::csv::Row row;
  while (core::csv::nextRow(in, lineNo, row, /*skipComments=*/true)) {
    const auto& cells = row.cells;
    if (!haveLayout) {
      double probe = 0;
      if (!parseDouble(cells[0], probe)) {  // a header
        for (std::size_t c = 0; c < cells.size(); ++c)
          for (std::size_t k = 0; k < kNames.size(); ++k)
            if (cells[c] == kNames[k]) {
              if (col[k] >= 0) fail(csvPath, lineNo, "column '" + cells[c] + "' appears twice");
              col[k] = static_cast<int>(c);
            }
        for (int k = 0; k < 4; ++k)
          if (col[k] < 0) fail(csvPath, lineNo, std::string("missing column '") + kNames[k] + "'");
        const int nDir = (col[4] >= 0) + (col[5] >= 0) + (col[6] >= 0);
        const int nQ = (col[8] >= 0) + (col[9] >= 0) + (col[10] >= 0) + (col[11] >= 0);
        const std::string bad = core::shaftColumnsProblem(nDir, nQ);
        if (!bad.empty()) fail(csvPath, lineNo, bad);
        haveLayout = true;
        continue;
      }
      // Headerless: t,x,y,z | t,x,y,z,buttons | t,x,y,z,dx,dy,dz | t,x,y,z,dx,dy,dz,buttons
      expectCols = cells.size();
      for (int k = 0; k < 4; ++k) col[k] = k;
      if (expectCols == 5) {
        col[7] = 4;
      } else if (expectCols == 7 || expectCols == 8) {
        col[4] = 4, col[5] = 5, col[6] = 6;
        if (expectCols == 8) col[7] = 7;
      } else if (expectCols != 4) {
        fail(csvPath, lineNo,
             std::to_string(expectCols) + " columns; expected t,x,y,z[,dx,dy,dz][,buttons]");
      }
      haveLayout = true;
    }
    if (expectCols != 0 && cells.size() != expectCols) {
      fail(csvPath, lineNo,
           std::to_string(cells.size()) + " columns, expected " + std::to_string(expectCols));
    }
    double v[12] = {0, 0, 0, 0, 0, 0, 1, static_cast<double>(kButtonSpin), 1, 0, 0, 0};
    for (std::size_t k = 0; k < 12; ++k) {
      if (col[k] < 0) continue;
      if (static_cast<std::size_t>(col[k]) >= cells.size()) {
        fail(csvPath, lineNo, std::string("missing value for '") + kNames[k] + "'");
      }
      if (!parseDouble(cells[col[k]], v[k])) {
        fail(csvPath, lineNo, std::string(kNames[k]) + " is not a number: '" + cells[col[k]] + "'");
      }
      if (!std::isfinite(v[k])) fail(csvPath, lineNo, std::string(kNames[k]) + " is not finite");
      if (k >= 1 && k <= 3 && std::abs(v[k]) > 1e4) {  // beyond 10 m: garbage, not a pose
        fail(csvPath, lineNo,
             "column " + std::to_string(col[k] + 1) + " (" + kNames[k] + ") is " + cells[col[k]] +
                 " mm, beyond the 10 m range");
      }
    }
    DeviceSample s;
    s.t = v[0];
    s.position = {v[1], v[2], v[3]};
    // The shaft, by the rules tool paths share (core/tool_path.h): the handpiece's rotation from
    // its home pose (shaft along +z), else the direction (+z without either).
    std::string bad;
    s.axis = col[8] >= 0 ? core::shaftAxisOfUnitQuaternion(v[8], v[9], v[10], v[11], bad)
                         : core::unitShaftDirection({v[4], v[5], v[6]}, bad);
    if (!bad.empty()) fail(csvPath, lineNo, bad);
    if (v[7] < 0 || v[7] != std::floor(v[7]) || v[7] > 4294967295.0) {
      fail(csvPath, lineNo, "buttons must be a non-negative integer bit mask");
    }
    s.buttons = static_cast<std::uint32_t>(v[7]);
    if (s.t < 0) fail(csvPath, lineNo, "time is negative");
    if (!rows.empty() && s.t < rows.back().t) fail(csvPath, lineNo, "time goes backwards");
    rows.push_back(s);
  }
  if (rows.empty()) throw InputError(csvPath + ": the device script has no samples");
  return rows;
}

ScriptedDevice::ScriptedDevice(const std::string& csvPath, double forceLimitN)
    : rows_(readDeviceCsv(csvPath)), forceLimit_(forceLimitN), name_("scripted:" + csvPath) {}

ScriptedDevice::ScriptedDevice(std::vector<DeviceSample> rows, double forceLimitN, std::string name)
    : rows_(std::move(rows)), forceLimit_(forceLimitN), name_(std::move(name)) {
  if (rows_.empty()) throw InputError(name_ + ": the device script has no samples");
  for (std::size_t i = 1; i < rows_.size(); ++i)
    if (rows_[i].t < rows_[i - 1].t) throw InputError(name_ + ": time goes backwards");
}

bool ScriptedDevice::poll(double t, DeviceSample& out) {
  if (cursor_ > 0 && t < rows_[cursor_].t) cursor_ = 0;  // time restarted (a second run)
  while (cursor_ + 1 < rows_.size() && rows_[cursor_ + 1].t <= t) ++cursor_;
  const DeviceSample& a = rows_[cursor_];
  out = a;
  out.t = t;
  if (cursor_ + 1 < rows_.size() && t > a.t) {
    const DeviceSample& b = rows_[cursor_ + 1];
    const double span = b.t - a.t;
    const double w = span > 0 ? std::min(1.0, (t - a.t) / span) : 1.0;
    out.position = core::lerp(a.position, b.position, w);
    out.axis = core::lerp(a.axis, b.axis, w);
  }
  return true;
}

}  // namespace tetdrill::haptics
