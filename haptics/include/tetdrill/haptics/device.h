// SPDX-License-Identifier: AGPL-3.0-or-later
// Haptic/input devices behind one small interface (STYLE.md: a virtual and a scripted device beside
// the real one, so everything above runs in tests without hardware).
#pragma once
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/haptics/lockfree.h"

namespace tetdrill::haptics {

using core::Vec3;

/// Button bit that makes the burr spin (erosion only happens while it spins).
inline constexpr std::uint32_t kButtonSpin = 0x1;

/// One reading of a device: the burr centre (mm, mesh frame), the shaft axis (unit, from the burr
/// towards the handle) and the buttons.
struct DeviceSample {
  /// Seconds since the simulation started, when the device measured the sample; a device that
  /// keeps returning an older t is stalled and faded out (SampleGuard).
  double t = 0.0;
  Vec3 position{};
  Vec3 axis{0.0, 0.0, 1.0};
  std::uint32_t buttons = kButtonSpin;
};

/// A device. poll() and sendForce() are called from the haptic thread only and must not allocate,
/// lock or wait; start()/stop() from the thread that owns the simulator.
class Device {
 public:
  virtual ~Device() = default;
  /// Human-readable name (no serial numbers).
  [[nodiscard]] virtual std::string name() const = 0;
  /// Largest force the device can output, N.
  [[nodiscard]] virtual double forceLimitN() const = 0;
  /// Reads the device at simulation time t. Returns false when the device is lost or has no data
  /// (the simulator then commands zero force and carries on).
  virtual bool poll(double t, DeviceSample& out) = 0;
  /// Commands a force (N, mesh frame; already clamped by the caller).
  virtual void sendForce(double t, const Vec3& forceN) = 0;
  /// True when a finite input (a script) has ended at time t.
  [[nodiscard]] virtual bool finished(double t) const { return false; }
  /// Duration of a finite input, s (0 when unbounded).
  [[nodiscard]] virtual double duration() const { return 0.0; }
  /// Background work (I/O threads, files); called before and after the loops.
  virtual void start() {}
  virtual void stop() {}
  /// Events where the device went away (hot-unplug), for the stats.
  [[nodiscard]] virtual std::uint64_t lostEvents() const { return 0; }
};

/// A device whose position is set from outside (the GUI's mouse, a test), lock-free.
class VirtualDevice final : public Device {
 public:
  explicit VirtualDevice(double forceLimitN = 3.0) : forceLimit_(forceLimitN) {}
  /// Any thread except the haptic one (single writer).
  void setPose(const Vec3& position, const Vec3& axis, std::uint32_t buttons = kButtonSpin);
  /// Simulates unplugging (false) and plugging back (true).
  void setConnected(bool connected) { connected_.store(connected, std::memory_order_release); }
  /// The last force commanded (for a GUI readout).
  [[nodiscard]] Vec3 lastForce() { return force_.read(); }

  [[nodiscard]] std::string name() const override { return "virtual"; }
  [[nodiscard]] double forceLimitN() const override { return forceLimit_; }
  bool poll(double t, DeviceSample& out) override;
  void sendForce(double t, const Vec3& forceN) override;
  [[nodiscard]] std::uint64_t lostEvents() const override {
    return lost_.load(std::memory_order_relaxed);
  }

 private:
  struct Pose {
    Vec3 position{};
    Vec3 axis{0.0, 0.0, 1.0};
    std::uint32_t buttons = kButtonSpin;
  };
  double forceLimit_;
  TripleBuffer<Pose> pose_;
  TripleBuffer<Vec3> force_;
  std::atomic<bool> connected_{true};
  bool wasConnected_ = true;  // haptic thread only
  std::atomic<std::uint64_t> lost_{0};
};

/// Replays a CSV `t,x,y,z[,dx,dy,dz][,buttons]` (seconds, mm, unit axis, button bits), with an
/// optional header naming the columns (then any order, extra columns ignored). Positions are
/// interpolated linearly in time; after the last row the device holds it and reports finished().
/// Without a buttons column the burr spins throughout.
/// With a header, the shaft may instead be given as the handpiece's rotation `qw,qx,qy,qz` (a unit
/// quaternion, |q| within 1e-3 of 1, mesh frame = patient LPS mm) from its home pose, where the
/// shaft points along +z from the burr towards the handle: axis = R(q) * (0,0,1)
/// (shaftAxisOfRotation). Not both dx,dy,dz and q. Without either the axis is +z.
class ScriptedDevice final : public Device {
 public:
  /// Throws InputError "FILE:LINE: problem" for a malformed file.
  explicit ScriptedDevice(const std::string& csvPath, double forceLimitN = 3.0);
  /// From rows already in memory (tests). Throws InputError when empty or time goes backwards.
  explicit ScriptedDevice(std::vector<DeviceSample> rows, double forceLimitN = 3.0,
                          std::string name = "scripted");

  [[nodiscard]] std::string name() const override { return name_; }
  [[nodiscard]] double forceLimitN() const override { return forceLimit_; }
  bool poll(double t, DeviceSample& out) override;
  void sendForce(double t, const Vec3& forceN) override {}
  [[nodiscard]] bool finished(double t) const override { return t > rows_.back().t; }
  [[nodiscard]] double duration() const override { return rows_.back().t; }
  [[nodiscard]] const std::vector<DeviceSample>& rows() const { return rows_; }

 private:
  std::vector<DeviceSample> rows_;
  std::size_t cursor_ = 0;  // haptic thread only: rows are visited in time order
  double forceLimit_;
  std::string name_;
};

/// The shaft axis R(q) * (0,0,1) of the handpiece rotated by quaternion (w,x,y,z) (normalised here;
/// a zero or non-finite q gives +z).
Vec3 shaftAxisOfRotation(double w, double x, double y, double z);

/// Parses the scripted CSV (see ScriptedDevice); `what` names the file in messages.
std::vector<DeviceSample> readDeviceCsv(const std::string& csvPath);

/// Decorator writing every sample (and the force commanded) to CSV
/// `t,x,y,z,dx,dy,dz,buttons,fx,fy,fz`, which ScriptedDevice can replay. The haptic thread only
/// pushes into a preallocated ring; a writer thread drains it to a temporary file renamed into
/// place by stop() (nothing half-written). Samples that find the ring full are counted, not waited
/// for.
class RecordingDevice final : public Device {
 public:
  RecordingDevice(std::unique_ptr<Device> inner, std::string csvPath);
  ~RecordingDevice() override;

  [[nodiscard]] std::string name() const override { return inner_->name() + "+record"; }
  [[nodiscard]] double forceLimitN() const override { return inner_->forceLimitN(); }
  bool poll(double t, DeviceSample& out) override;
  void sendForce(double t, const Vec3& forceN) override;
  [[nodiscard]] bool finished(double t) const override { return inner_->finished(t); }
  [[nodiscard]] double duration() const override { return inner_->duration(); }
  void start() override;
  /// Stops the writer, flushes and renames the file. Throws InputError when it cannot be written.
  void stop() override;
  [[nodiscard]] std::uint64_t lostEvents() const override { return inner_->lostEvents(); }
  [[nodiscard]] std::uint64_t written() const { return written_.load(); }
  [[nodiscard]] std::uint64_t dropped() const { return dropped_.load(); }
  [[nodiscard]] Device& inner() { return *inner_; }

 private:
  struct Row {
    DeviceSample s;
    Vec3 force{};
    bool valid = false;
  };
  void writerLoop();

  std::unique_ptr<Device> inner_;
  std::string path_;
  std::optional<core::StagedFile> staged_;  // the temporary being written, from start() to stop()
  SpscQueue<Row> ring_;
  Row pending_{};  // haptic thread: sample waiting for its force
  bool havePending_ = false;
  std::thread writer_;
  std::atomic<bool> stopWriter_{false};
  std::atomic<std::uint64_t> written_{0};
  std::atomic<std::uint64_t> dropped_{0};
  std::atomic<bool> writeFailed_{false};
  bool started_ = false;
};

}  // namespace tetdrill::haptics
