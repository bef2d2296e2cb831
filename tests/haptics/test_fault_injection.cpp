// SPDX-License-Identifier: AGPL-3.0-or-later
// Fault injection for the force loop (issue 14): a device that stalls, returns NaN, infinite or
// absurd poses, jumps 100 mm in one tick, sends time backwards, disconnects mid-contact, or (HID)
// floods reports, and a haptic loop that stops commanding a HID device. In every case: the force
// never exceeds the limit, is never NaN, fades to zero within the documented time, the run
// carries on, and a jump erodes nothing along its way. The real-thread cases also run under TSan.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <mutex>
#include <thread>

#include "simulator_test_config.h"
#include "tetdrill/haptics/hid.h"
#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {
namespace {

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

core::HierarchicalMesh cube() {
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  return core::HierarchicalMesh(std::move(m), core::ErosionParams{4});
}

// Down the z axis at (0.3, -0.2) from z = 8 to z = 2.5 (the top face is at z = 5) in 0.6 s, held
// until endS, spinning: in contact and eroding from about 0.3 s on.
ScriptedDevice drill(double endS) {
  DeviceSample a;
  a.position = {0.3, -0.2, 8.0};
  DeviceSample b = a;
  b.t = 0.6;
  b.position[2] = 2.5;
  DeviceSample c = b;
  c.t = endS;
  return ScriptedDevice({a, b, c});
}

enum class Fault { kNone, kStall, kNaN, kInfinite, kHuge, kJump, kTimeBackwards, kDisconnect };

const char* faultName(Fault f) {
  static constexpr std::array<const char*, 8> kNames{
      "none", "stall", "NaN", "infinite", "1e308", "jump 100 mm", "time backwards", "disconnect"};
  return kNames[static_cast<std::size_t>(f)];
}

// Wraps a device and corrupts what it returns in [from, to). Haptic thread only; no allocation.
class FaultyDevice final : public Device {
 public:
  FaultyDevice(Device& inner, Fault fault, double from, double to)
      : inner_(inner), fault_(fault), from_(from), to_(to) {}
  std::string name() const override { return std::string("faulty:") + faultName(fault_); }
  double forceLimitN() const override { return inner_.forceLimitN(); }
  double duration() const override { return inner_.duration(); }
  bool finished(double t) const override { return inner_.finished(t); }
  std::uint64_t lostEvents() const override { return lost_.load(); }
  void setFault(Fault f, double from, double to) {  // before run() only
    fault_ = f;
    from_ = from;
    to_ = to;
  }
  bool poll(double t, DeviceSample& out) override {
    const bool ok = inner_.poll(t, out);
    const bool active = t >= from_ && t < to_;
    if (!active) {
      frozen_ = false;
      return ok;
    }
    constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
    constexpr double kInf = std::numeric_limits<double>::infinity();
    switch (fault_) {
      case Fault::kNone:
        break;
      case Fault::kStall:  // the same sample, with its old time stamp, over and over
        if (!frozen_) {
          frozen_ = true;
          held_ = out;
        }
        out = held_;
        break;
      case Fault::kNaN:
        out.position[0] = kNaN;
        break;
      case Fault::kInfinite:
        out.position[1] = kInf;
        out.axis[2] = -kInf;
        break;
      case Fault::kHuge:
        out.position = {1e308, -1e308, 1e308};
        break;
      case Fault::kJump:
        out.position[0] += 100.0;
        break;
      case Fault::kTimeBackwards:
        out.t = t - 1.0;
        break;
      case Fault::kDisconnect:
        if (!gone_) lost_.fetch_add(1);
        gone_ = true;
        return false;
    }
    gone_ = false;
    return ok;
  }
  void sendForce(double t, const Vec3& f) override { inner_.sendForce(t, f); }

 private:
  Device& inner_;
  Fault fault_;
  double from_, to_;
  bool frozen_ = false, gone_ = false;
  DeviceSample held_{};
  std::atomic<std::uint64_t> lost_{0};
};

constexpr double kFrom = 1.0, kTo = 1.3;           // fault window, s (in contact, eroding)
constexpr double kStaleS = 0.050, kFadeS = 0.020;  // SampleGuardParams defaults (documented)

void expectForcesSane(const Simulator& sim, const char* what) {
  for (const auto& f : sim.forceLog()) {
    ASSERT_TRUE(std::isfinite(norm(f.force))) << what << " at t = " << f.t;
    ASSERT_LE(norm(f.force), 3.0 * (1 + 1e-12)) << what << " at t = " << f.t;
  }
}

double maxForce(const Simulator& sim, double from, double to) {
  double m = 0.0;
  for (const auto& f : sim.forceLog()) {
    if (f.t >= from && f.t < to) m = std::max(m, norm(f.force));
  }
  return m;
}

TEST(FaultInjection, EveryFaultGivesBoundedFiniteForceThatReachesZeroAndTheRunCarriesOn) {
  ScriptedDevice reference(drill(2.0));
  Simulator clean(cube(), reference, testConfig());
  const SimulationStats cs = clean.runDeterministic();
  ASSERT_GT(maxForce(clean, kFrom, kTo), 0.3);  // the window is in contact
  ASSERT_GT(cs.erosionEvents, 5u);
  for (Fault fault : {Fault::kNaN, Fault::kInfinite, Fault::kHuge, Fault::kTimeBackwards,
                      Fault::kDisconnect, Fault::kStall}) {
    SCOPED_TRACE(faultName(fault));
    ScriptedDevice inner(drill(2.0));
    FaultyDevice dev(inner, fault, kFrom, kTo);
    Simulator sim(cube(), dev, testConfig());
    const SimulationStats s = sim.runDeterministic();
    EXPECT_EQ(s.ticks, 2000u);  // carried on to the end
    EXPECT_TRUE(s.allForcesFinite);
    expectForcesSane(sim, faultName(fault));
    // Zero force from the first faulty tick, or (stall) after the documented stale + fade time.
    const double zeroFrom = fault == Fault::kStall ? kFrom + kStaleS + kFadeS : kFrom;
    EXPECT_EQ(maxForce(sim, zeroFrom + 1e-9, kTo), 0.0);
    if (fault == Fault::kStall) {
      EXPECT_GT(maxForce(sim, kFrom, kFrom + kStaleS), 0.3);  // held, then faded
      double previous = 4.0;
      for (const auto& f : sim.forceLog()) {
        if (f.t < kFrom + kStaleS || f.t > zeroFrom) continue;
        EXPECT_LE(norm(f.force), previous + 1e-9) << "not fading at t = " << f.t;
        previous = norm(f.force);
      }
    }
    EXPECT_GT(maxForce(sim, kTo + 0.1, 2.0), 0.3);  // back in contact afterwards
    if (fault != Fault::kDisconnect) {
      EXPECT_GT(s.rejectedSamples, 0u);
    }
    // Nothing eroded away from the drill path.
    for (const Vec3& p : sim.erosionSites()) {
      EXPECT_NEAR(p[0], 0.3, 1e-6);
      EXPECT_NEAR(p[1], -0.2, 1e-6);
    }
  }
}

// The burr presses 0.5 mm into the flat top face (0.4 N, above the 0.3 N erosion threshold)
// without spinning until t = 1 s, then spins; the jump comes 2.1 ms later.
ScriptedDevice pressThenSpin() {
  DeviceSample a;
  a.position = {0.3, -0.2, 8.0};
  a.buttons = 0;
  DeviceSample b = a;
  b.t = 0.5;
  b.position[2] = 6.0;
  DeviceSample c = b;
  c.t = 1.0;
  c.buttons = kButtonSpin;
  DeviceSample d = c;
  d.t = 2.0;
  return ScriptedDevice({a, b, c, d});
}
constexpr double kJumpFrom = 1.0021;

TEST(FaultInjection, AJumpOf100MmErodesNothingAlongIt) {
  // Pressing on the top face and spinning, the burr jumps 100 mm along +x for 0.3 s, then back.
  // Swept, each jump would carve a trench through the top of the cube from x = 0.3 to x = 5.
  const auto run = [](const SampleGuardParams& guard, SimulationStats& stats) {
    ScriptedDevice inner(pressThenSpin());
    FaultyDevice dev(inner, Fault::kJump, kJumpFrom, kJumpFrom + 0.3);
    SimulatorConfig c = testConfig();
    c.guard = guard;
    auto sim = std::make_unique<Simulator>(cube(), dev, c);
    stats = sim->runDeterministic();
    return sim;
  };
  SimulationStats s;
  const auto sim = run(SampleGuardParams{}, s);
  EXPECT_TRUE(s.allForcesFinite);
  expectForcesSane(*sim, "jump");
  EXPECT_EQ(s.rejectedSweeps, 2u);  // out and back
  EXPECT_GE(s.rejectedSamples, 2u);
  double maxX = -1e9;
  for (const Vec3& p : sim->erosionSites()) maxX = std::max(maxX, p[0]);
  EXPECT_LE(maxX, 0.3 + 1e-6);
  // Negative control: with the guard opened wide the same run does carve along the jump, so the
  // assertion above can fail.
  SampleGuardParams open;
  open.maxJumpMm = open.maxSweepMm = 1e9;
  SimulationStats so;
  const auto opened = run(open, so);
  EXPECT_EQ(so.rejectedSweeps, 0u);
  double openMaxX = -1e9;
  for (const Vec3& p : opened->erosionSites()) openMaxX = std::max(openMaxX, p[0]);
  EXPECT_GT(openMaxX, 50.0) << "the unguarded jump did not erode: the test cannot fail";
  EXPECT_GT(so.removedVolumeMm3, s.removedVolumeMm3);
}

TEST(FaultInjection, SampleGuardVerdicts) {
  SampleGuard g;
  DeviceSample s;
  s.t = 0.0;
  s.axis = {0, 0, 2};
  EXPECT_TRUE(g.check(0.0, true, s).usable);
  EXPECT_DOUBLE_EQ(s.axis[2], 1.0);  // normalised
  s.t = 0.001;
  s.position = {0, 0, 19.9};
  EXPECT_TRUE(g.check(0.001, true, s).usable);
  s.t = 0.002;
  s.position = {0, 0, 40};
  EXPECT_EQ(g.check(0.002, true, s).fault, SampleFault::kJump);
  s.t = 0.003;
  EXPECT_TRUE(g.check(0.003, true, s).usable);  // a real move is followed from the next tick
  s.position = {10001, 0, 40};
  EXPECT_EQ(g.check(0.004, true, s).fault, SampleFault::kOutOfRange);
  s.position = {0, 0, 40};
  s.axis = {0, 0, 0};
  EXPECT_EQ(g.check(0.005, true, s).fault, SampleFault::kOutOfRange);
  s.axis = {0, 0, 1};
  s.t = 0.001;
  EXPECT_EQ(g.check(0.006, true, s).fault, SampleFault::kTimeBackwards);
  EXPECT_EQ(g.check(0.007, false, s).fault, SampleFault::kNoData);
  EXPECT_EQ(g.rejected(), 4u);
  EXPECT_FALSE(sweepAllowed(SampleGuardParams{}, {0, 0, 0}, {0, 0, 21}, 0.004));
  EXPECT_TRUE(sweepAllowed(SampleGuardParams{}, {0, 0, 0}, {0, 0, 21}, 0.05));  // 1 m/s * 50 ms
}

TEST(FaultInjectionRealThreads, FaultsOneAfterAnotherInARealTimeRun) {
  // All faults in turn, 120 ms each, on the real threads (TSan runs this too).
  ScriptedDevice inner(drill(1.8));
  struct Cycling final : Device {
    explicit Cycling(Device& d) : inner(d) {}
    Device& inner;
    std::array<FaultyDevice*, 7> faults{};
    std::string name() const override { return "cycling"; }
    double forceLimitN() const override { return inner.forceLimitN(); }
    double duration() const override { return inner.duration(); }
    bool poll(double t, DeviceSample& out) override {
      const auto k = static_cast<std::size_t>(std::max(0.0, t - 0.8) / 0.12);
      if (t < 0.8 || k >= faults.size()) return inner.poll(t, out);
      return faults[k]->poll(t, out);
    }
    void sendForce(double t, const Vec3& f) override { inner.sendForce(t, f); }
  } dev(inner);
  std::vector<std::unique_ptr<FaultyDevice>> owned;
  const std::array<Fault, 7> order{Fault::kNaN,       Fault::kStall,         Fault::kInfinite,
                                   Fault::kJump,      Fault::kTimeBackwards, Fault::kHuge,
                                   Fault::kDisconnect};
  for (std::size_t k = 0; k < order.size(); ++k) {
    const double from = 0.8 + 0.12 * static_cast<double>(k);
    owned.push_back(std::make_unique<FaultyDevice>(inner, order[k], from, from + 0.12));
    dev.faults[k] = owned.back().get();
  }
  Simulator sim(cube(), dev, testConfig());
  const SimulationStats s = sim.run();
  EXPECT_TRUE(s.allForcesFinite);
  EXPECT_LE(s.maxForceN, 3.0 * (1 + 1e-12));
  EXPECT_GT(s.rejectedSamples, 100u);
  EXPECT_GT(s.ticks, 500u);  // it carried on (a loose bound: TSan slows the loop)
  for (const Vec3& p : sim.erosionSites()) {
    EXPECT_NEAR(p[0], 0.3, 1e-6);
    EXPECT_NEAR(p[1], -0.2, 1e-6);
  }
}

// ---- HID: a flood of reports, and a haptic loop that stops commanding ---------------------------

struct Wire {
  std::mutex m;
  std::vector<std::vector<std::uint8_t>> written;
  std::atomic<std::uint64_t> reads{0};
  bool flood = false;
};

class WireTransport final : public HidTransport {
 public:
  WireTransport(Wire& w, DeviceProfile p) : w_(w), p_(std::move(p)) {}
  std::vector<HidDeviceInfo> enumerate() override { return {{p_.vid, p_.pid, "/dev/w", "w"}}; }
  std::unique_ptr<HidConnection> open(const HidDeviceInfo&) override {
    return std::make_unique<Conn>(w_);
  }

 private:
  class Conn final : public HidConnection {
   public:
    explicit Conn(Wire& w) : w_(w) {}
    int read(std::uint8_t* buf, std::size_t size, int) override {
      if (!w_.flood) return 0;
      // Every read returns at once: valid full-scale reports mixed with garbage of any length.
      const std::uint64_t n = w_.reads.fetch_add(1);
      const std::size_t len = std::min<std::size_t>(size, 1 + (n * 7919) % 64);
      for (std::size_t i = 0; i < len; ++i)
        buf[i] = static_cast<std::uint8_t>((n * 31 + i * 17) & 0xff);
      if (n % 3 == 0 && size >= 13) {
        buf[0] = 0x01;
        for (int i = 1; i < 13; i += 2) {
          buf[i] = 0xff;
          buf[i + 1] = (n % 2 != 0) ? 0x7f : 0x80;  // +32767 / -32768
        }
        return 13;
      }
      return static_cast<int>(len);
    }
    int write(const std::uint8_t* buf, std::size_t size) override {
      std::lock_guard<std::mutex> lock(w_.m);
      w_.written.emplace_back(buf, buf + size);
      return static_cast<int>(size);
    }

   private:
    Wire& w_;
  };
  Wire& w_;
  DeviceProfile p_;
};

DeviceProfile forceProfile() {
  return loadDeviceProfile(std::string(TETDRILL_SOURCE_DIR) +
                           "/data/devices/generic-3dof-force.json");
}

double writtenFx(const std::vector<std::uint8_t>& r) {  // int16 at byte 1, 1000 counts per N
  return static_cast<std::int16_t>(r[1] | (r[2] << 8)) / 1000.0;
}

TEST(FaultInjection, HidForceFadesWhenTheHapticLoopStopsCommanding) {
  Wire w;
  const DeviceProfile p = forceProfile();
  HidDevice dev(std::make_unique<WireTransport>(w, p), {p}, HidDevice::Options{});
  dev.ioStep(0.0);
  ASSERT_TRUE(dev.connected());
  dev.sendForce(0.0, {2.0, 0.0, 0.0});
  const auto fxAt = [&](double t) {
    dev.ioStep(t);
    std::lock_guard<std::mutex> lock(w.m);
    return writtenFx(w.written.back());
  };
  EXPECT_NEAR(fxAt(0.001), 2.0, 1e-3);
  EXPECT_NEAR(fxAt(0.050), 2.0, 1e-3);  // kept alive while fresh enough
  EXPECT_NEAR(fxAt(0.061), 1.0, 2e-3);  // half-way through the 20 ms fade
  EXPECT_EQ(fxAt(0.0711), 0.0);         // zero 70 ms after the last command
  EXPECT_EQ(fxAt(0.5), 0.0);
  dev.sendForce(0.5, {1.5, 0.0, 0.0});  // the loop is back
  EXPECT_NEAR(fxAt(0.501), 1.5, 1e-3);
}

TEST(FaultInjectionRealThreads, HidReportFloodKeepsTheLoopOnTimeAndForcesBounded) {
  Wire w;
  w.flood = true;
  const DeviceProfile p = forceProfile();
  HidDevice::Options o;
  o.home = {0.3, -0.2, 4.0};  // inside the cube: full-scale deflections push it about
  HidDevice dev(std::make_unique<WireTransport>(w, p), {p}, o);
  SimulatorConfig c = testConfig();
  c.durationS = 0.6;
  Simulator sim(cube(), dev, c);
  const SimulationStats s = sim.run();
  EXPECT_TRUE(s.allForcesFinite);
  EXPECT_LE(s.maxForceN, 3.0 * (1 + 1e-12));
  EXPECT_GT(s.ticks, 200u);
  EXPECT_GT(w.reads.load(), 1000u);  // it was flooded
  std::lock_guard<std::mutex> lock(w.m);
  ASSERT_FALSE(w.written.empty());  // force reports still went out
  for (const auto& r : w.written) EXPECT_LE(std::abs(writtenFx(r)), 3.3 + 1e-3);
}

}  // namespace
}  // namespace tetdrill::haptics
