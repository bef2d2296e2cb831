// SPDX-License-Identifier: AGPL-3.0-or-later
// HID devices: 3Dconnexion-class 6-DoF input (split or single report layout, rate or position
// mode) and force output described by a device profile (data/devices/*.json), including a HID PID
// (Physical Interface Device) constant-force effect. hidapi sits behind HidTransport, so the
// parsing, encoding and hot-plug logic run in tests with recorded bytes.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/lockfree.h"

namespace tetdrill::haptics {

// ---- device profiles ---------------------------------------------------------------------------

/// How 6-DoF input reports are laid out.
enum class ReportLayout {
  kSplit,   ///< report 1: tx,ty,tz; report 2: rx,ry,rz; report 3: buttons (older 3Dconnexion)
  kSingle,  ///< report 1: tx,ty,tz,rx,ry,rz; report 3: buttons (newer 3Dconnexion)
};

/// How the axes drive the tool.
enum class DriveMode {
  kRate,      ///< deflection is a velocity (mm/s at full scale)
  kPosition,  ///< deflection is an offset from the home position (mm at full scale)
};

/// How forces are sent.
enum class ForceOutputKind {
  kNone,              ///< input only (a SpaceMouse)
  kAxes,              ///< one output report with int16 little-endian force per axis
  kPidConstantForce,  ///< HID PID: Set Effect (direction) + Set Constant Force (magnitude)
};

/// A device profile (data/devices/*.json).
struct DeviceProfile {
  std::string name;
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  // input
  ReportLayout layout = ReportLayout::kSplit;
  std::uint8_t translationReport = 1;
  std::uint8_t rotationReport = 2;
  std::uint8_t buttonsReport = 3;
  double axisFullScale = 350.0;         ///< raw count of a full deflection
  std::array<int, 3> axisMap{0, 1, 2};  ///< device axis feeding mesh x, y, z
  std::array<double, 3> axisSign{1, 1, 1};
  DriveMode mode = DriveMode::kRate;
  double rateMmPerS = 40.0;  ///< rate mode: speed at full deflection
  double rangeMm = 20.0;     ///< position mode: offset at full deflection
  double deadband = 0.02;    ///< fraction of full scale ignored around zero
  /// 6: the rotation axes tilt the shaft (rotationDeflection, HidDevice::poll); 3: they are
  /// ignored and the shaft keeps HidDevice::Options::axis (input.dof).
  int dof = 6;
  double rotationRangeDeg = 45.0;     ///< position mode: tilt at full deflection
  double rotationRateDegPerS = 90.0;  ///< rate mode: angular speed at full deflection
  // force output
  ForceOutputKind force = ForceOutputKind::kNone;
  double forceLimitN = 0.0;                     ///< device maximum (0 for input-only devices)
  std::uint8_t forceReport = 0;                 ///< kAxes: report id
  std::size_t forceReportSize = 8;              ///< kAxes: bytes including the id
  std::array<int, 3> forceAxisOffset{1, 3, 5};  ///< kAxes: byte offset of fx, fy, fz
  double countsPerN = 1000.0;                   ///< kAxes: counts per newton; PID: magnitude per N
  // HID PID (constant force)
  std::uint8_t pidSetEffectReport = 1;
  std::uint8_t pidSetConstantForceReport = 5;
  std::uint8_t pidEffectOperationReport = 10;
  std::uint8_t pidEffectBlockIndex = 1;
  std::int32_t pidMagnitudeMax = 10000;  ///< logical maximum of the magnitude field
};

/// Reads a profile; throws InputError "FILE: problem" (missing field, bad VID/PID, ...).
DeviceProfile loadDeviceProfile(const std::string& jsonPath);
/// Parses a profile from JSON text; `what` names the source.
DeviceProfile parseDeviceProfile(const std::string& jsonText, const std::string& what);
/// Every *.json profile in a folder (sorted by file name); bad files throw.
std::vector<DeviceProfile> loadDeviceProfiles(const std::string& folder);

// ---- pure report parsing and encoding ----------------------------------------------------------

/// Latest raw state of a 6-DoF device.
struct SixDofState {
  std::array<std::int16_t, 3> translation{};
  std::array<std::int16_t, 3> rotation{};
  std::uint32_t buttons = 0;
};

/// What a parsed input report updated.
enum ReportParts : unsigned { kNothing = 0, kTranslation = 1, kRotation = 2, kButtons = 4 };

/// Parses one input report (byte 0 = report id) into `state`; returns the parts updated, kNothing
/// for an unknown id or a report too short for its id (state unchanged).
unsigned parseSixDofReport(std::span<const std::uint8_t> report, const DeviceProfile& profile,
                           SixDofState& state);

/// Maps raw translation to a normalised deflection in [-1, 1] per mesh axis (axis map, signs,
/// dead band).
Vec3 deflection(const SixDofState& state, const DeviceProfile& profile);

/// Maps raw rotation to a normalised rotation vector in [-1, 1] per mesh axis: the same axis map,
/// signs and dead band as the translation, times the determinant of the signed map (a rotation
/// vector is a pseudo-vector: a mirroring map turns it the other way). Zero for dof 3 profiles.
Vec3 rotationDeflection(const SixDofState& state, const DeviceProfile& profile);

/// `axis` rotated by the rotation vector `rotationRad` (direction = rotation axis, length = angle
/// in radians, right-handed; Rodrigues' formula), normalised. Pure, no allocation.
Vec3 rotateAxis(const Vec3& axis, const Vec3& rotationRad);

/// One output report (fixed capacity, no allocation).
struct HidReport {
  std::array<std::uint8_t, 64> bytes{};
  std::size_t size = 0;
};

/// Encodes the kAxes force report: each axis rounded to counts, clamped to int16 and to the
/// profile's force limit first.
HidReport encodeAxesForce(const DeviceProfile& profile, const Vec3& forceN);

/// HID PID constant force: the reports that set the force (Set Effect with the direction in the
/// device's x-y plane, then Set Constant Force with the magnitude). The start report is separate.
/// Layouts follow the PID 1.0 example descriptor:
///   Set Effect:         [id, block, type=1 (constant), duration u16 (0xFFFF = infinite),
///                        trigger repeat u16, sample period u16, gain u8, trigger button u8,
///                        axes enable u8 (x|y), direction x u8, direction y u8]  (14 bytes)
///   Set Constant Force: [id, block, magnitude i16]  (4 bytes)
///   Effect Operation:   [id, block, op u8 (1 start, 3 stop), loop count u8]  (4 bytes)
/// Direction: polar angle of (fx, fy) in units of 360/256 degrees. Magnitude: |(fx, fy)| in N
/// times countsPerN, clamped to the force limit and to pidMagnitudeMax.
std::array<HidReport, 2> encodePidConstantForce(const DeviceProfile& profile, const Vec3& forceN);
/// Effect Operation report: start (true) or stop (false) the constant-force effect.
HidReport encodePidEffectOperation(const DeviceProfile& profile, bool start);

// ---- transport ---------------------------------------------------------------------------------

/// An enumerated HID interface (no serial numbers: they can identify a person's equipment).
struct HidDeviceInfo {
  std::uint16_t vid = 0;
  std::uint16_t pid = 0;
  std::string path;
  std::string product;
};

/// An open HID device.
class HidConnection {
 public:
  virtual ~HidConnection() = default;
  /// Reads one input report into buf waiting at most timeoutMs: bytes read, 0 when none came,
  /// -1 on error (the device went away).
  virtual int read(std::uint8_t* buf, std::size_t size, int timeoutMs) = 0;
  /// Writes one output report (byte 0 = report id): bytes written or -1 on error.
  virtual int write(const std::uint8_t* buf, std::size_t size) = 0;
};

/// Enumeration and opening (hidapi in the program, recorded bytes in tests).
class HidTransport {
 public:
  virtual ~HidTransport() = default;
  /// Connected HID interfaces (all of them; matching against profiles is done by the caller).
  virtual std::vector<HidDeviceInfo> enumerate() = 0;
  /// Opens one; nullptr when that fails.
  virtual std::unique_ptr<HidConnection> open(const HidDeviceInfo& info) = 0;
};

/// hidapi (hidraw backend). Throws ProcessingError when hid_init fails.
std::unique_ptr<HidTransport> makeHidapiTransport();

/// The device profiles of the source tree or of the install prefix (data/devices), whichever
/// exists (the source tree first: a build runs from it).
std::string defaultDeviceProfileFolder();

/// Parses "VID:PID" in hex (e.g. "256f:c635" or "0x256f:0xc635"); throws InputError.
std::pair<std::uint16_t, std::uint16_t> parseVidPid(const std::string& text);

// ---- the HID device ----------------------------------------------------------------------------

/// A HID device: an I/O thread enumerates (every pollIntervalS while nothing is connected), opens
/// the first interface matching a profile (and the requested VID:PID, if any), reads reports,
/// writes forces, and notices unplugging; the haptic thread only exchanges snapshots with it.
class HidDevice final : public Device {
 public:
  struct Options {
    std::optional<std::pair<std::uint16_t, std::uint16_t>> vidPid;  ///< only this device
    Vec3 home{};  ///< burr position when the device connects (mm, mesh frame)
    /// Shaft axis at home (unit, burr -> handle, mesh frame). A dof-3 profile keeps it; a dof-6
    /// profile tilts it by the device's rotation about the burr centre (see poll()).
    Vec3 axis{0.0, 0.0, 1.0};
    double hotplugPollS = 0.5;  ///< enumeration interval while disconnected
    int readTimeoutMs = 2;
    /// The I/O thread re-sends the last force as a keep-alive; when the haptic loop stops
    /// commanding (stalled, crashed), that force fades to zero over forceFadeS once it is
    /// forceStaleS old, so a device is never left pushing.
    double forceStaleS = 0.050;
    double forceFadeS = 0.020;
  };
  HidDevice(std::unique_ptr<HidTransport> transport, std::vector<DeviceProfile> profiles,
            Options options);
  ~HidDevice() override;

  [[nodiscard]] std::string name() const override;
  /// The connected (or, before connecting, the most restrictive) profile's limit; input-only
  /// devices report 0 and get no force.
  [[nodiscard]] double forceLimitN() const override;
  /// The burr centre from the translation (rate: integrated velocity; position: home + offset)
  /// and, for dof-6 profiles, the shaft axis from the rotation: rate mode integrates the angular
  /// velocity rotationDeflection * rotationRateDegPerS into the axis, position mode sets
  /// axis = rotateAxis(home axis, rotationDeflection * rotationRangeDeg). Both rotate about the
  /// burr centre, which stays where the translation puts it. No allocation, no lock.
  bool poll(double t, DeviceSample& out) override;
  void sendForce(double t, const Vec3& forceN) override;
  void start() override;
  void stop() override;
  [[nodiscard]] std::uint64_t lostEvents() const override { return lost_.load(); }
  [[nodiscard]] bool connected() const { return connected_.load(std::memory_order_acquire); }
  [[nodiscard]] std::uint64_t enumerations() const { return enumerations_.load(); }
  [[nodiscard]] std::uint64_t reportsParsed() const { return reports_.load(); }
  /// Matching devices that were found but could not be opened (usually permissions: see
  /// packaging/60-tetdrill-haptics.rules).
  [[nodiscard]] std::uint64_t openFailures() const { return openFailures_.load(); }
  /// Runs one iteration of the I/O loop on the calling thread (tests drive it step by step).
  void ioStep(double nowS);

 private:
  struct InputSnapshot {
    SixDofState state{};
    std::int64_t connection = -1;  ///< connection number; -1 when disconnected
    int profile = -1;              ///< index into profiles_
  };
  void ioLoop();
  void disconnect();
  void publishInput();

  std::unique_ptr<HidTransport> transport_;
  std::vector<DeviceProfile> profiles_;
  Options options_;
  // I/O thread state
  std::unique_ptr<HidConnection> conn_;
  int profileIndex_ = -1;
  std::int64_t connectionCount_ = 0;
  SixDofState state_{};
  double nextEnumerateS_ = 0.0;
  bool pidStarted_ = false;
  double forceAtS_ = 0.0;  ///< I/O time of the newest force from the haptic loop
  double sentFade_ = 1.0;  ///< fade of the last force written
  Vec3 lastForce_{};       ///< newest force from the haptic loop
  // shared
  TripleBuffer<InputSnapshot> input_;
  TripleBuffer<Vec3> force_;
  std::atomic<int> activeProfile_{-1};
  std::atomic<bool> connected_{false};
  std::atomic<std::uint64_t> lost_{0};
  std::atomic<std::uint64_t> enumerations_{0};
  std::atomic<std::uint64_t> reports_{0};
  std::atomic<std::uint64_t> openFailures_{0};
  std::atomic<bool> stop_{false};
  std::thread io_;
  // haptic thread state
  std::int64_t seenConnection_ = -1;
  Vec3 position_{};
  Vec3 axis_{0.0, 0.0, 1.0};
  double lastPollT_ = 0.0;
};

}  // namespace tetdrill::haptics
