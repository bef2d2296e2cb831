// SPDX-License-Identifier: AGPL-3.0-or-later
// Checks every device sample before the force loop uses it, so that a faulty device (NaN or
// absurd poses, time running backwards, a 100 mm jump in one tick, a stalled sample stream) can
// never produce a force above the limit, a NaN force, or erosion along a jump.
#pragma once
#include <cstdint>

#include "tetdrill/haptics/device.h"

namespace tetdrill::haptics {

/// Limits of a plausible device stream. Defaults: a hand moves well under 1 m/s.
struct SampleGuardParams {
  double maxCoordinateMm = 10000.0;  ///< |x|, |y|, |z| beyond 10 m: garbage
  double maxJumpMm = 20.0;           ///< a larger move in one haptic tick is a glitch or teleport
  /// Collision side: the burr is swept (and erodes) between two collision steps only when it
  /// moved at most max(maxSweepMm, maxSpeedMmPerS * dt); a larger move re-places it, uneroded.
  double maxSweepMm = 20.0;
  double maxSpeedMmPerS = 1000.0;
  /// A device whose own sample time (DeviceSample::t) stops advancing is stalled: its force fades
  /// to zero over fadeS after staleAfterS (the same times as stale contact data).
  double staleAfterS = 0.050;
  double fadeS = 0.020;
};

/// Why a sample was not used.
enum class SampleFault : std::uint8_t {
  kNone,
  kNoData,         ///< poll() returned false (lost, unplugged)
  kNotFinite,      ///< NaN or infinite position or axis
  kOutOfRange,     ///< a coordinate beyond maxCoordinateMm, or a zero axis
  kTimeBackwards,  ///< DeviceSample::t smaller than the previous sample's
  kJump,           ///< moved more than maxJumpMm since the previous sample
  kStalled,        ///< DeviceSample::t has not advanced for staleAfterS + fadeS
};

/// The verdict on one sample.
struct GuardedSample {
  bool usable = false;  ///< false: the tick commands zero force, as for a lost device
  double fade = 1.0;    ///< multiply the force by this (1 fresh .. 0 stalled)
  SampleFault fault = SampleFault::kNone;
};

/// Haptic-thread sample checker (no allocation, no locks).
class SampleGuard {
 public:
  explicit SampleGuard(SampleGuardParams params = {}) : params_(params) {}
  /// Checks the sample polled at simulation time t (`polled` is poll()'s result) and normalises
  /// its axis. After a jump the new position becomes the reference: a device that really moved
  /// (re-homed) is followed from the next tick on, a one-tick glitch costs two ticks.
  GuardedSample check(double t, bool polled, DeviceSample& sample);
  /// Samples rejected so far (any fault except kNoData).
  [[nodiscard]] std::uint64_t rejected() const { return rejected_; }
  [[nodiscard]] const SampleGuardParams& params() const { return params_; }

 private:
  SampleGuardParams params_;
  bool haveLast_ = false;
  Vec3 lastPosition_{};
  double lastSampleT_ = 0.0;
  double advancedAtT_ = 0.0;  ///< simulation time when DeviceSample::t last advanced
  std::uint64_t rejected_ = 0;
};

/// Collision side: may the burr be swept from `from` to `to` in dt seconds (see maxSweepMm)?
bool sweepAllowed(const SampleGuardParams& params, const Vec3& from, const Vec3& to, double dt);

}  // namespace tetdrill::haptics
