// SPDX-License-Identifier: AGPL-3.0-or-later
#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>

#include "tetdrill/core/error.h"
#include "tetdrill/haptics/hid.h"
#include "tetdrill/haptics/timing.h"

namespace tetdrill::haptics {

HidDevice::HidDevice(std::unique_ptr<HidTransport> transport, std::vector<DeviceProfile> profiles,
                     Options options)
    : transport_(std::move(transport)), profiles_(std::move(profiles)), options_(options) {
  if (!transport_) throw InputError("hid: no transport");
  if (profiles_.empty()) throw InputError("hid: no device profiles");
  position_ = options_.home;
  axis_ = rotateAxis(options_.axis, {0.0, 0.0, 0.0});  // normalised (a zero axis stays as given)
}

HidDevice::~HidDevice() {
  stop_.store(true);
  if (io_.joinable()) io_.join();
}

std::string HidDevice::name() const {
  const int p = activeProfile_.load(std::memory_order_acquire);
  if (p >= 0) return "hid:" + profiles_[static_cast<std::size_t>(p)].name;
  return "hid";
}

double HidDevice::forceLimitN() const {
  const int p = activeProfile_.load(std::memory_order_acquire);
  if (p >= 0) return profiles_[static_cast<std::size_t>(p)].forceLimitN;
  // Before a device connects: the most restrictive limit among the devices that could connect.
  double lim = -1;
  for (const auto& pr : profiles_) {
    if (options_.vidPid &&
        (pr.vid != options_.vidPid->first || pr.pid != options_.vidPid->second)) {
      continue;
    }
    lim = lim < 0 ? pr.forceLimitN : std::min(lim, pr.forceLimitN);
  }
  return std::max(0.0, lim);
}

void HidDevice::publishInput() {
  InputSnapshot s;
  s.state = state_;
  s.connection = conn_ ? connectionCount_ : -1;
  s.profile = conn_ ? profileIndex_ : -1;
  input_.write(s);
}

void HidDevice::disconnect() {
  conn_.reset();
  profileIndex_ = -1;
  pidStarted_ = false;
  connected_.store(false, std::memory_order_release);
  lost_.fetch_add(1);
  publishInput();
}

void HidDevice::ioStep(double nowS) {
  if (!conn_) {
    if (nowS < nextEnumerateS_) return;
    nextEnumerateS_ = nowS + options_.hotplugPollS;
    enumerations_.fetch_add(1);
    for (const HidDeviceInfo& info : transport_->enumerate()) {
      if (options_.vidPid &&
          (info.vid != options_.vidPid->first || info.pid != options_.vidPid->second)) {
        continue;
      }
      for (std::size_t i = 0; i < profiles_.size(); ++i) {
        if (profiles_[i].vid != info.vid || profiles_[i].pid != info.pid) continue;
        auto c = transport_->open(info);
        if (!c) {
          openFailures_.fetch_add(1);
          continue;
        }
        conn_ = std::move(c);
        profileIndex_ = static_cast<int>(i);
        ++connectionCount_;
        state_ = SixDofState{};
        pidStarted_ = false;
        forceAtS_ = nowS;
        sentFade_ = 1.0;
        activeProfile_.store(profileIndex_, std::memory_order_release);
        connected_.store(true, std::memory_order_release);
        publishInput();
        return;
      }
    }
    return;
  }
  const DeviceProfile& prof = profiles_[static_cast<std::size_t>(profileIndex_)];
  std::array<std::uint8_t, 64> buf{};
  bool changed = false;
  for (int k = 0; k < 16; ++k) {
    const int n = conn_->read(buf.data(), buf.size(), k == 0 ? options_.readTimeoutMs : 0);
    if (n < 0) {
      disconnect();
      nextEnumerateS_ = nowS + options_.hotplugPollS;
      return;
    }
    if (n == 0) break;
    if (parseSixDofReport(std::span<const std::uint8_t>(buf.data(), static_cast<std::size_t>(n)),
                          prof, state_) != kNothing) {
      reports_.fetch_add(1);
      changed = true;
    }
  }
  if (changed) publishInput();
  if (prof.force == ForceOutputKind::kNone) return;
  bool fresh = false;
  const Vec3 commanded = force_.read(&fresh);
  if (fresh) {
    lastForce_ = commanded;
    forceAtS_ = nowS;
  }
  // No new command for a while (the haptic loop stalled): fade the held force out.
  const double age = nowS - forceAtS_;
  double fade = 1.0;
  if (age > options_.forceStaleS) {
    fade = options_.forceFadeS > 0.0
               ? std::clamp(1.0 - (age - options_.forceStaleS) / options_.forceFadeS, 0.0, 1.0)
               : 0.0;
  }
  const Vec3 f{lastForce_[0] * fade, lastForce_[1] * fade, lastForce_[2] * fade};
  // A PID effect persists on the device: send only changes. The plain axes report is re-sent
  // every I/O step as a keep-alive (such devices drop the force when reports stop).
  if (!fresh && pidStarted_ && fade == sentFade_) return;
  sentFade_ = fade;
  bool ok = true;
  if (prof.force == ForceOutputKind::kAxes) {
    const HidReport r = encodeAxesForce(prof, f);
    ok = conn_->write(r.bytes.data(), r.size) >= 0;
  } else {
    for (const HidReport& r : encodePidConstantForce(prof, f))
      ok = ok && conn_->write(r.bytes.data(), r.size) >= 0;
    if (ok && !pidStarted_) {
      const HidReport start = encodePidEffectOperation(prof, true);
      ok = conn_->write(start.bytes.data(), start.size) >= 0;
      pidStarted_ = ok;
    }
  }
  if (!ok) {
    disconnect();
    nextEnumerateS_ = nowS + options_.hotplugPollS;
  }
}

void HidDevice::ioLoop() {
  const std::int64_t t0 = monotonicNs();
  while (!stop_.load(std::memory_order_acquire)) {
    try {
      ioStep(static_cast<double>(monotonicNs() - t0) * 1e-9);
    } catch (const std::exception&) {
      // A transport failure (out of memory while enumerating, ...) is a lost device, not a crash.
      if (conn_) disconnect();
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    if (!conn_) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (conn_) {  // leave the device with no force on
    const DeviceProfile& prof = profiles_[static_cast<std::size_t>(profileIndex_)];
    if (prof.force == ForceOutputKind::kAxes) {
      const HidReport r = encodeAxesForce(prof, {0, 0, 0});
      conn_->write(r.bytes.data(), r.size);
    } else if (prof.force == ForceOutputKind::kPidConstantForce) {
      const HidReport r = encodePidEffectOperation(prof, false);
      conn_->write(r.bytes.data(), r.size);
    }
  }
}

void HidDevice::start() {
  if (io_.joinable()) return;
  stop_.store(false);
  io_ = std::thread([this] { ioLoop(); });
}

void HidDevice::stop() {
  stop_.store(true, std::memory_order_release);
  if (io_.joinable()) io_.join();
}

bool HidDevice::poll(double t, DeviceSample& out) {
  const InputSnapshot& s = input_.read();
  if (s.connection < 0 || s.profile < 0) {
    seenConnection_ = -1;
    return false;
  }
  const DeviceProfile& prof = profiles_[static_cast<std::size_t>(s.profile)];
  if (s.connection != seenConnection_) {  // (re)connected: start from home
    seenConnection_ = s.connection;
    position_ = options_.home;
    axis_ = rotateAxis(options_.axis, {0.0, 0.0, 0.0});
    lastPollT_ = t;
  }
  const Vec3 d = deflection(s.state, prof);
  const Vec3 r = rotationDeflection(s.state, prof);  // zero for dof-3 profiles
  constexpr double kRadPerDeg = 3.14159265358979323846 / 180.0;
  if (prof.mode == DriveMode::kRate) {
    const double dt = std::clamp(t - lastPollT_, 0.0, 0.1);
    for (int k = 0; k < 3; ++k) position_[k] += d[k] * prof.rateMmPerS * dt;
    const double w = prof.rotationRateDegPerS * kRadPerDeg * dt;
    axis_ = rotateAxis(axis_, {r[0] * w, r[1] * w, r[2] * w});
  } else {
    for (int k = 0; k < 3; ++k) position_[k] = options_.home[k] + d[k] * prof.rangeMm;
    const double a = prof.rotationRangeDeg * kRadPerDeg;
    axis_ = rotateAxis(options_.axis, {r[0] * a, r[1] * a, r[2] * a});
  }
  lastPollT_ = t;
  out.t = t;
  out.position = position_;
  out.axis = prof.dof == 6 ? axis_ : options_.axis;
  out.buttons = s.state.buttons;
  return true;
}

void HidDevice::sendForce(double t, const Vec3& forceN) { force_.write(forceN); }

}  // namespace tetdrill::haptics
