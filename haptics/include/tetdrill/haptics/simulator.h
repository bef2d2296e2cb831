// SPDX-License-Identifier: AGPL-3.0-or-later
// The three-thread simulator of the paper's §3: a haptic thread (device -> force at 1-4 kHz), a
// collision thread (contact, erosion) and a rendering thread (or a headless consumer of the
// changed root tets). They share nothing live: the haptic thread publishes ToolState, the
// collision thread publishes ContactSnapshot, both through triple buffers, and changed roots go
// through a ChangedRootChannel. The haptic loop never allocates, locks or waits (except for its
// own deadline).
#pragma once
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "tetdrill/core/contact.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/structure_monitor.h"
#include "tetdrill/core/tool.h"
#include "tetdrill/haptics/burr.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/force_model.h"
#include "tetdrill/haptics/lockfree.h"
#include "tetdrill/haptics/pedal.h"
#include "tetdrill/haptics/sample_guard.h"
#include "tetdrill/haptics/spin.h"
#include "tetdrill/haptics/timing.h"
#include "tetdrill/haptics/virtual_fixture.h"

namespace tetdrill::haptics {

/// What one erosion step changed on the visible surface: the triangles of the changed render
/// cells (StepResult::changedCells) of the changed roots, extracted once on the collision thread
/// with the core's exact corners and barycentric coordinates
/// (HierarchicalMesh::forEachVisibleTriangle), and the exact capsules that eroded. The collision
/// surface is updated from these triangles; the renderer then replaces the same render cells
/// with them (BoneScene::updateCellsFrom). When the queue to the renderer was full, the cells
/// and capsules of the dropped steps ride along with the next step that gets through (nothing
/// is lost, only late; SimulationStats::surfacesDropped counts the drops).
struct StepSurface {
  struct Root {
    std::uint32_t root = 0;
    std::uint64_t cells = 0;  ///< render cells replaced (bit c: cell c)
    std::uint32_t first = 0;  ///< its triangles: triangles[first, first + count)
    std::uint32_t count = 0;
    /// Of `cells`, those the mesh changed in (or owed by a dropped entry); the others only are
    /// near the capsules (SimulatorConfig::moreRenderCells).
    std::uint64_t changed = 0;
  };
  double t = 0.0;           ///< simulation time of the step, s
  std::vector<Root> roots;  ///< sorted by root
  std::vector<core::VisibleTriangle> triangles;
  /// The capsules that changed the mesh, in order: each step's exact swept burr, or, where the
  /// energy budget limited the step, the capsule it really cut (core::cutCapsule).
  std::vector<core::Capsule> capsules;
};

/// Several step surfaces (oldest first) as one: every root's cells take the triangles of the
/// newest entry that replaced them, and the capsules are concatenated. Applying the result equals
/// applying the entries in order, but shades each triangle once (a GUI frame takes ~8 steps).
StepSurface mergeStepSurfaces(const std::vector<std::unique_ptr<StepSurface>>& steps);

/// What one collision step did (SimulatorConfig::onCollisionStep), for session recordings: a
/// replay calls erode(burr, budget) with budget.energyJ = energyJ where eroded is true.
struct CollisionStepInfo {
  double t = 0.0;      ///< simulation time, s
  core::Capsule burr;  ///< swept since the previous step, mm
  Vec3 axis{0.0, 0.0, 1.0};
  bool spinning = false;
  bool eroded = false;   ///< erode(burr, budget) was called
  bool changed = false;  ///< the step changed the surface (its burr shades the cut)
  double energyJ = 0.0;  ///< ErosionBudget::energyJ given to it
  Vec3 forceN{};         ///< force of the haptic tick whose sample this step used, N
  double removedMm3 = 0.0;
  /// Where `changed`: the capsule the step really cut (core::cutCapsule: the burr, with the
  /// budget's cut radius when the energy ran out). It shades the cut and is what the step
  /// surface carries; a replay of (burr, energyJ) gives it again bit for bit.
  core::Capsule cut{};
};

/// The drill's speed and load (spin.h), off by default (then the burr spins at full speed
/// whenever the spin button is held, as before). On (a burr from the catalogue, a pedal): the
/// spin follows the command (the pedal's level, else the spin button) with spin-up, spin-down
/// and stall; erosion energy scales with the speed; the low-speed drag is added to the force.
struct DrillParams {
  bool enabled = false;
  SpinParams spin{};
  double friction = 0.0;  ///< the burr's friction coefficient (load torque and drag)
  std::string burr;       ///< the burr's id ("cutting:4"), for the stats; "" none chosen
  /// The spin command (may be null: the spin button). Read by the haptic loop (lock-free);
  /// started and stopped with the run.
  std::shared_ptr<PedalSource> pedal;
};

/// Simulator settings. Defaults: 1 kHz haptics, 250 Hz collision, a 2 mm burr.
struct SimulatorConfig {
  double hapticHz = 1000.0;    ///< 100..10000
  double collisionHz = 250.0;  ///< upper bound; a step that takes longer just runs slower
  /// 0: the device's script length (5 s for unbounded devices); +infinity: until stop() (GUI).
  double durationS = 0.0;
  core::ToolParams tool{};
  core::ContactParams contact{};
  HapticParams haptic{};  ///< forceLimitN is lowered to the device's limit
  ErosionDriveParams erosion{};
  /// Plausibility of device samples (NaN, 10 m, jumps, time backwards, stalls) and of sweeps.
  SampleGuardParams guard{};
  core::ErosionBudget budget{};
  /// Sleep-then-spin: wake at least this long before each haptic deadline and spin the rest.
  double spinUs = 100.0;
  /// Lengthen the spin to cover the sleep's recent worst wake-up delay (a decaying maximum), up to
  /// 40 % of the period, so a quiet machine spins little and a loaded one stays on time.
  bool adaptiveSpin = true;
  bool realtimePriority = true;  ///< try SCHED_FIFO for the haptic thread (silently skipped)
  /// A tick that starts later than this after its deadline counts as late (fraction of a period).
  double lateFraction = 0.2;
  std::size_t changedQueueCapacity = 1u << 14;
  /// Called on the consumer thread for every changed root (a renderer rebuilds those roots).
  std::function<void(std::uint32_t root)> onChangedRoot;
  /// Called on the consumer thread with every step's changed surface (StepSurface, extracted
  /// once on the collision thread, passed by pointer through a lock-free queue). Unset and
  /// pullStepSurfaces off: nothing is extracted beyond the collision surface's needs.
  std::function<void(std::unique_ptr<StepSurface>)> onStepSurface;
  /// The step surfaces are taken by Simulator::popStepSurface() from one other thread (a GUI
  /// timer) instead of the consumer thread: the hand-off collision thread -> GUI is one
  /// lock-free queue.
  bool pullStepSurfaces = false;
  /// Capacity of that queue (rounded up to a power of two; one entry per eroding step). A full
  /// queue drops the step's entry and carries its cells and capsules over to the next one.
  std::size_t stepSurfaceQueueCapacity = 256;
  /// Called on the collision thread with the capsule of every step that changed the surface:
  /// appends render cells beyond the changed ones that the renderer must replace too (roots and
  /// cell masks; e.g. the cells whose smooth-cut corners the new capsule moves,
  /// render::SurfaceShading::rootsNearCopy). They go into the StepSurface only.
  std::function<void(const core::Capsule&, std::vector<std::uint32_t>&,
                     std::vector<std::uint64_t>&)>
      moreRenderCells;
  /// Called on the collision thread after each erosion step that changed something, with the mesh
  /// (the only thread that may read it while running); e.g. to copy a surface for a renderer.
  std::function<void(const core::HierarchicalMesh&, const core::StepResult&)> onErosion;
  /// Structures at risk (may be null): the haptic loop adds the virtual fixture's force inside
  /// their margins (read-only, lock-free; the total stays within the force limit).
  std::shared_ptr<const core::StructureMonitor> structures;
  FixtureParams fixture{};
  DrillParams drill{};
  /// Called on the collision thread every step with the burr swept since the previous step
  /// (e.g. to record distances to structures).
  std::function<void(const core::Capsule& burr)> onBurrStep;
  /// Called on the collision thread at the end of every step that onBurrStep saw, with what the
  /// step did (e.g. to record the session, core/recording.h).
  std::function<void(const CollisionStepInfo& step)> onCollisionStep;
  /// Test hooks, called on the haptic thread just before the first and after the last tick (to
  /// count allocations inside the loop).
  std::function<void()> onHapticLoopEnter;
  std::function<void()> onHapticLoopExit;
};

/// Percentiles in microseconds.
struct Quantiles {
  double p50 = 0, p99 = 0, p999 = 0, max = 0;
};

/// What a run measured (the `--stats` JSON).
struct SimulationStats {
  double targetHz = 0, achievedHz = 0;
  std::uint64_t ticks = 0, lateTicks = 0, skippedTicks = 0;
  double onTimeFraction = 0;
  double lateThresholdUs = 0;
  Quantiles periodUs, tickUs;
  bool realtimePriority = false;
  double collisionHz = 0;
  std::uint64_t collisionSteps = 0;
  Quantiles collisionStepUs;
  Quantiles contactToForceUs;  ///< collision result computed -> first haptic tick using it
  double maxForceN = 0, forceLimitN = 0;
  std::uint64_t clampedTicks = 0, staleTicks = 0, deviceLostTicks = 0, deviceLostEvents = 0;
  std::uint64_t rejectedSamples = 0;  ///< device samples SampleGuard refused (zero force)
  std::uint64_t rejectedSweeps = 0;  ///< collision steps where the burr jumped: re-placed, uneroded
  std::uint64_t erosionEvents = 0;   ///< erosion steps that removed material
  double removedVolumeMm3 = 0;
  double remainingVolumeMm3 = 0;
  std::uint64_t changedRootsReceived = 0, consumerOverflows = 0;
  /// Step surfaces handed to the renderer's queue, and those dropped because it was full
  /// (their cells and capsules went with a later entry), and the roots whose cells were still
  /// owed to the renderer when the run ended (the queue was full to the end).
  std::uint64_t surfacesPublished = 0, surfacesDropped = 0, surfaceRootsOwedAtEnd = 0;
  std::size_t surfaceQueueCapacity = 0;
  double durationS = 0;
  bool allForcesFinite = true;
  std::string device;
  // The drill model (DrillParams::enabled; the stats JSON has "burr" and "drill" only then).
  bool drillModel = false;
  std::string burr;                  ///< "" when none was chosen
  double specificEnergyJPerMm3 = 0;  ///< ErosionBudget of the run
  std::string pedal;                 ///< the pedal's name, "" for the spin button
  double meanRpm = 0, peakRpm = 0;   ///< over all haptic ticks
  double timeStalledS = 0;           ///< commanded to spin but stalled by the load
};

/// What the simulator is doing now, for a GUI's readouts and plots while run() runs. The haptic
/// thread publishes its part every kLiveEveryTicks ticks, the collision thread its part after
/// every step, each through a TripleBuffer (no locks, no waiting, no allocation).
struct LiveTelemetry {
  double t = 0.0;                ///< simulation time of the haptic part, s
  Vec3 toolPosition{};           ///< burr centre from the device (mm, mesh frame)
  Vec3 toolAxis{0.0, 0.0, 1.0};  ///< shaft axis, burr towards handle
  bool spinning = false;
  bool deviceOk = false;  ///< the device gave data at the last published tick
  Vec3 forceN{};          ///< force commanded at that tick (already clamped)
  bool contact = false;   ///< the collision result in use touched the bone
  double hapticHz = 0.0;  ///< ticks per second over the last ~0.25 s
  std::uint64_t ticks = 0;
  double collisionHz = 0.0;  ///< collision steps per second over the last ~0.25 s
  std::uint64_t collisionSteps = 0;
  std::uint64_t erosionEvents = 0;
  double removedVolumeMm3 = 0.0;      ///< removed by this run so far
  std::uint64_t surfacesDropped = 0;  ///< StepSurface entries dropped so far (queue full)
  double rpm = 0.0;                   ///< drill speed (DrillParams; 0 when the model is off)
  bool stalled = false;
};

/// Selects a burr of the catalogue: radius, contact stiffness, specific energy (budget),
/// friction, and turns the drill model on.
void applyBurr(SimulatorConfig& config, const Burr& burr);

/// Stats as the JSON of `tetdrill simulate --stats`.
std::string statsToJson(const SimulationStats& s);

/// Owns the mesh while it runs (the collision thread is its only user).
class Simulator {
 public:
  /// Throws InputError on out-of-range settings.
  Simulator(core::HierarchicalMesh mesh, Device& device, SimulatorConfig config);
  ~Simulator();

  /// Runs the three real threads in real time until the duration or the script ends, or stop().
  SimulationStats run();
  /// The same loop logic on the calling thread with a virtual clock: a haptic tick every
  /// 1/hapticHz, a collision step every 1/collisionHz, the consumer drained after each.
  /// Deterministic.
  SimulationStats runDeterministic();
  /// Asks a running run() to finish (any thread); a stop() before run() makes it return at once.
  void stop() { stopRequested_.store(true, std::memory_order_release); }

  /// The newest LiveTelemetry (the haptic and collision parts as last published). Safe from one
  /// other thread (a single reader, e.g. the GUI's timer) while run() runs, and before or after.
  [[nodiscard]] LiveTelemetry live() const;
  /// Haptic ticks between two publications of the live telemetry.
  static constexpr std::uint64_t kLiveEveryTicks = 8;

  /// The next step surface (SimulatorConfig::pullStepSurfaces; one reader thread, while run()
  /// runs or after it returned). Lock-free; false when none is waiting.
  bool popStepSurface(std::unique_ptr<StepSurface>& out);
  /// Queues one more step surface with whatever dropped entries still owe (cells and capsules),
  /// if the queue has room. Runs at the end of every run; call it again after run() returned
  /// (the reader's thread may then act as the writer) until surfaceRootsOwed() is 0, popping
  /// in between.
  void flushOwedSurfaces();
  [[nodiscard]] std::size_t surfaceRootsOwed() const {
    return owedRoots_.size() + (owedCapsules_.empty() ? 0 : 1);
  }

  /// Moves the mesh out (after run() returned; the simulator must not run again afterwards).
  [[nodiscard]] core::HierarchicalMesh takeMesh() { return std::move(mesh_); }
  [[nodiscard]] const core::HierarchicalMesh& mesh() const { return mesh_; }
  [[nodiscard]] core::HierarchicalMesh& mesh() { return mesh_; }
  /// Per-tick force log of the last deterministic run (time, force) for tests.
  struct ForceSample {
    double t;
    Vec3 force;
    double pressureN;
  };
  [[nodiscard]] const std::vector<ForceSample>& forceLog() const { return forceLog_; }
  /// Drill speed per haptic tick of the last deterministic run (DrillParams on).
  struct SpinSample {
    double t, command, rpm;
    bool stalled;
  };
  [[nodiscard]] const std::vector<SpinSample>& spinLog() const { return spinLog_; }
  /// Where erosion removed material (burr centres of the steps that removed volume).
  [[nodiscard]] const std::vector<Vec3>& erosionSites() const { return erosionSites_; }

 private:
  struct HapticState;
  struct CollisionState;
  /// The haptic thread's part of LiveTelemetry.
  struct HapticLive {
    double t = 0.0;
    Vec3 position{}, axis{0.0, 0.0, 1.0}, force{};
    bool spinning = false, deviceOk = false, contact = false, stalled = false;
    double hz = 0.0, rpm = 0.0;
    std::uint64_t ticks = 0;
  };
  /// The collision thread's part.
  struct CollisionLive {
    double hz = 0.0;
    std::uint64_t steps = 0, erosionEvents = 0, surfacesDropped = 0;
    double removed = 0.0;
  };
  /// The threads' parts of LiveTelemetry (simulator_live.cpp).
  void publishHapticLive(const ToolState& ts, bool contact, HapticState& hs);
  void publishCollisionLive(double t, CollisionState& cs);
  void fillOutcome(SimulationStats& s, const HapticState& hs, const CollisionState& cs) const;
  void hapticTick(double t, std::int64_t nowNs, HapticState& hs);
  /// The drill model's part of a haptic tick (DrillParams on; simulator_drill.cpp): steps the
  /// spin under the previous tick's load and adds the low-speed drag to `fixture`; returns the
  /// speed fraction.
  double drillTick(double t, bool ok, std::uint32_t buttons, const ContactSnapshot& c,
                   Vec3& fixture, HapticState& hs);
  void fillDrillOutcome(SimulationStats& s, const HapticState& hs) const;
  void collisionStep(double t, CollisionState& cs);
  void consumeChanged(std::uint64_t& received);
  /// Extracts the changed cells (with what earlier drops still owe) into a StepSurface, updates
  /// the collision surface from it and queues it for the renderer (collision thread).
  void publishStepSurface(double t, const core::StepResult& r, const core::Capsule* burr);
  [[nodiscard]] bool publishesSurfaces() const {
    return config_.pullStepSurfaces || static_cast<bool>(config_.onStepSurface);
  }
  void hapticThread(std::int64_t startNs, double duration);
  void collisionThread(std::int64_t startNs);
  void consumerThread();
  double effectiveDuration() const;
  /// Fresh per-run state for run() and runDeterministic(); `logForces`: keep the per-tick logs.
  void resetRun(bool logForces);

  core::HierarchicalMesh mesh_;
  Device& device_;
  SimulatorConfig config_;
  core::Tool tool_;
  core::ContactDetector detector_;
  core::BorderSurface surface_;
  HapticController controller_;
  SampleGuard guard_;

  TripleBuffer<ToolState> toolBuffer_;
  TripleBuffer<ContactSnapshot> contactBuffer_;
  // Written by the haptic / collision thread, read by live() (mutable: reading swaps slots).
  mutable TripleBuffer<HapticLive> hapticLive_;
  mutable TripleBuffer<CollisionLive> collisionLive_;
  ChangedRootChannel changed_;
  SpscQueue<StepSurface*> surfaces_;  ///< collision -> renderer; ownership moves with the pointer
  std::uint64_t surfacesPublished_ = 0, surfacesDropped_ = 0;
  /// What dropped entries still owe the renderer (collision thread): cells per root, the roots
  /// with a non-zero mask, the capsules.
  std::vector<std::uint64_t> owedCells_;
  std::vector<std::uint32_t> owedRoots_;
  std::vector<core::Capsule> owedCapsules_;
  std::vector<std::uint32_t> nearRoots_;  ///< scratch for moreRenderCells
  std::vector<std::uint64_t> nearCells_;
  std::atomic<bool> stopRequested_{false};
  std::atomic<bool> hapticDone_{false};
  std::atomic<bool> collisionDone_{false};

  // Results, each written by one thread and read after join.
  DurationHistogram periodHist_, tickHist_, latencyHist_, stepHist_;
  std::unique_ptr<HapticState> haptic_;
  std::unique_ptr<CollisionState> collision_;
  std::uint64_t consumerReceived_ = 0, consumerOverflows_ = 0;
  std::vector<ForceSample> forceLog_;
  std::vector<SpinSample> spinLog_;
  std::vector<Vec3> erosionSites_;
  bool logForces_ = false;
};

}  // namespace tetdrill::haptics
