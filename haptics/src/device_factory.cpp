// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/haptics/device_factory.h"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "tetdrill/core/error.h"

namespace tetdrill::haptics {

namespace fs = std::filesystem;

std::string profileFolder(const std::string& given) {
  if (!given.empty()) {
    std::error_code ec;
    if (!fs::is_directory(given, ec)) throw InputError("profile folder: '" + given + "' not found");
    return given;
  }
  if (const char* env = std::getenv("TETDRILL_DEVICE_PROFILES"); env != nullptr && *env != 0) {
    return env;
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "tetdrill" / "devices";
    if (fs::is_directory(installed, ec)) return installed.string();
  }
  return defaultDeviceProfileFolder();
}

Vec3 aboveMesh(const core::TetMesh& mesh, double liftMm) {
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::size_t i = 0; i < mesh.numPoints(); ++i)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], mesh.points[3 * i + d]);
      hi[d] = std::max(hi[d], mesh.points[3 * i + d]);
    }
  return {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, hi[2] + liftMm};
}

std::unique_ptr<Device> makeDevice(const std::string& spec, const std::string& profiles,
                                   const core::TetMesh& mesh, double burrRadiusMm,
                                   double forceLimitN) {
  if (spec.rfind("scripted:", 0) == 0) {
    const std::string file = spec.substr(9);
    std::error_code ec;
    if (file.empty()) throw InputError("device spec: scripted:PATH.csv needs a file");
    if (!fs::is_regular_file(file, ec)) throw InputError("device spec: '" + file + "' not found");
    return std::make_unique<ScriptedDevice>(file, forceLimitN);
  }
  if (spec == "virtual") {
    auto v = std::make_unique<VirtualDevice>(forceLimitN);
    v->setPose(aboveMesh(mesh, 2.0 * burrRadiusMm), {0, 0, 1}, 0);
    return v;
  }
  if (spec == "hid" || spec.rfind("hid:", 0) == 0) {
    HidDevice::Options opt;
    if (spec.size() > 4) opt.vidPid = parseVidPid(spec.substr(4));
    auto list = loadDeviceProfiles(profileFolder(profiles));
    if (opt.vidPid) {
      const bool known = std::any_of(list.begin(), list.end(), [&](const DeviceProfile& p) {
        return p.vid == opt.vidPid->first && p.pid == opt.vidPid->second;
      });
      if (!known) {
        throw InputError("device spec: no device profile for " + spec.substr(4) +
                         " (see data/devices/*.json)");
      }
    }
    if (list.empty()) throw InputError("device spec: no device profiles found");
    opt.home = aboveMesh(mesh, 2.0 * burrRadiusMm);
    return std::make_unique<HidDevice>(makeHidapiTransport(), std::move(list), opt);
  }
  throw InputError("device spec: unknown device '" + spec +
                   "' (use scripted:PATH.csv, virtual, hid or hid:VID:PID)");
}

std::vector<HidDeviceInfo> connectedHidDevices(
    const std::string& profiles, std::optional<std::pair<std::uint16_t, std::uint16_t>> vidPid) {
  const std::vector<DeviceProfile> list = loadDeviceProfiles(profileFolder(profiles));
  std::vector<HidDeviceInfo> found;
  for (HidDeviceInfo& info : makeHidapiTransport()->enumerate()) {
    if (vidPid && (info.vid != vidPid->first || info.pid != vidPid->second)) continue;
    const auto p = std::find_if(list.begin(), list.end(), [&](const DeviceProfile& pr) {
      return pr.vid == info.vid && pr.pid == info.pid;
    });
    if (p == list.end()) continue;
    if (info.product.empty()) info.product = p->name;
    found.push_back(std::move(info));
  }
  return found;
}

}  // namespace tetdrill::haptics
