// SPDX-License-Identifier: AGPL-3.0-or-later
// Force rendering (§3.3): a penalty spring with damping on the contact plane that the (slower)
// collision thread last computed, extrapolated to the device position between collision updates;
// clamped to the device maximum; faded to zero when the contact data goes stale. Plus the
// "sufficient pressure" rule that turns force into erosion energy. Pure functions of their inputs
// and a virtual time, so they are tested deterministically.
#pragma once
#include <cstdint>

#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::haptics {

using core::Vec3;

/// What the collision thread publishes for the haptic thread (trivially copyable).
struct ContactSnapshot {
  std::uint64_t sequence = 0;  ///< 0: nothing computed yet
  double computedAtS = 0.0;    ///< simulation time when it was computed
  double toolTimeS = 0.0;      ///< time of the tool state it was computed for
  Vec3 toolPosition{};         ///< burr centre used for the collision query
  bool active = false;         ///< the burr touches the surface
  Vec3 normal{};               ///< push-out direction (unit): minus the penetration direction
  double depthMm = 0.0;        ///< burr penetration at toolPosition
  bool passive = false;        ///< the shaft touches (deepest passive contact)
  Vec3 passiveNormal{};
  double passiveDepthMm = 0.0;
  /// Where that shaft point sits along the shaft, mm from the burr centre, and the shaft axis the
  /// query used: a 6-DoF device that turns the handpiece between collision steps moves the point
  /// by passiveAlongMm * (axis now - toolAxis), which the haptic tick extrapolates too.
  double passiveAlongMm = 0.0;
  Vec3 toolAxis{0.0, 0.0, 1.0};
};

/// What the haptic thread publishes for the collision thread (trivially copyable).
struct ToolState {
  std::uint64_t sequence = 0;
  double t = 0.0;
  bool valid = false;  ///< false while the device is lost
  Vec3 position{};
  Vec3 axis{0.0, 0.0, 1.0};
  bool spinning = false;
  double pressureN = 0.0;  ///< spring force magnitude on the burr before clamping (the "pressure")
  Vec3 forceN{};           ///< force commanded at this tick (clamped), N: for recordings
  double speed = 1.0;      ///< spin speed as a fraction of the maximum (DrillParams; else 1)
};

/// Force-loop parameters; the defaults suit a desktop haptic device (a few newtons, mm workspace).
struct HapticParams {
  double stiffnessNPerMm = 0.8;   ///< penalty spring
  double dampingNsPerMm = 0.002;  ///< along the contact normal, only while in contact
  double forceLimitN = 3.0;       ///< the device maximum; the command never exceeds it
  double staleAfterS = 0.050;     ///< contact data older than this starts fading
  double fadeS = 0.020;           ///< ... and reaches zero force this much later
  double velocityFilter = 0.2;    ///< exponential smoothing of the device velocity (0..1, 1 = raw)
};

/// One tick's result.
struct ForceOutput {
  Vec3 force{};             ///< commanded, clamped, faded (N)
  double unclampedN = 0.0;  ///< magnitude before clamping and fading
  double pressureN = 0.0;   ///< burr spring force magnitude (input to the erosion rule)
  double depthMm = 0.0;     ///< extrapolated burr penetration
  double fade = 1.0;        ///< 1 fresh .. 0 stale
  bool clamped = false;
};

/// The haptic thread's force computation. tick() never allocates.
class HapticController {
 public:
  explicit HapticController(HapticParams params = {}) : params_(params) {}

  /// The force at time t for the device at `position`, from the latest contact snapshot.
  /// `deviceValid` false (device lost): zero force, and the velocity filter restarts.
  /// `extraForceN` (e.g. a virtual fixture) is added before the clamp to the force limit.
  /// `axis` (unit, may be null: unchanged) is the shaft axis now, for the shaft contact's
  /// extrapolation under rotation (ContactSnapshot::passiveAlongMm).
  ForceOutput tick(double t, const Vec3& position, bool deviceValid, const ContactSnapshot& contact,
                   const Vec3& extraForceN = {}, const Vec3* axis = nullptr);
  [[nodiscard]] const HapticParams& params() const { return params_; }
  void setForceLimit(double n) { params_.forceLimitN = n; }
  /// The smoothed device velocity of the last tick, mm/s.
  [[nodiscard]] const Vec3& velocity() const { return velocity_; }

 private:
  HapticParams params_;
  bool haveLast_ = false;
  double lastT_ = 0.0;
  Vec3 lastPosition_{};
  Vec3 velocity_{};
};

/// The erosion rule: energy flows only while the burr spins and the pressure reaches the
/// threshold ("when a sufficient pressure is exerted"); the density-dependent cost is applied by
/// HierarchicalMesh::erode(Capsule, ErosionBudget&).
struct ErosionDriveParams {
  double pressureThresholdN = 0.3;     ///< below this the burr only rubs
  double joulesPerNewtonSecond = 1.0;  ///< energy rate per newton of pressure while spinning
  double maxStoredJ = 0.5;             ///< cap on energy carried over between steps
};

/// Energy for one collision step of length dt (s): 0 unless spinning and pressure >= threshold.
double erosionEnergy(const ErosionDriveParams& p, bool spinning, double pressureN, double dt);

}  // namespace tetdrill::haptics
