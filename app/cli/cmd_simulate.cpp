// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill simulate`: the three-thread simulator (haptics, collision+erosion, a headless consumer
// of the changed root tets) in real time, driven by a scripted, virtual or HID device.
// Every input is checked before the threads start; outputs are written to temporary files and
// renamed into place only after the run succeeded.
#include <atomic>
#include <chrono>
#include <csignal>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <thread>

#include "burr_options.h"
#include "cli_support.h"
#include "commands.h"
#include "session_record.h"
#include "structure_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/device_factory.h"
#include "tetdrill/haptics/hid.h"
#include "tetdrill/haptics/simulator.h"
#include "tetdrill/haptics/step_recording.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/session.h"

namespace tetdrill::cli {
namespace {

namespace fs = std::filesystem;

/// The running simulator, for Ctrl-C: stop() is a lock-free atomic store, safe in a handler.
std::atomic<haptics::Simulator*> gRunning{nullptr};

extern "C" void onInterrupt(int) {
  if (haptics::Simulator* s = gRunning.load()) s->stop();
}

struct SimulateOptions {
  std::string mesh;
  std::string device;
  std::string duration = "0";
  std::string hapticHz = "1000";
  std::string collisionHz = "250";
  std::string radius = "2";
  std::string dmax = "5";
  std::string threads = "auto";
  std::string forceLimit;
  std::string profiles;
  std::string record;
  std::string out;
  std::string stats;
  StructureCliOptions structures;
  bool noFixture = false;
  std::string recordSession;
  DrillCliOptions drill;  // --burr, --burrs, --pedal, --max-rpm (burr_options.h)
};

void runSimulate(const SimulateOptions& o) {
  haptics::SimulatorConfig cfg;
  cfg.durationS = parseNumber(o.duration, "--duration");
  if (cfg.durationS < 0 || cfg.durationS > 24 * 3600) {
    throw InputError("--duration: must be 0..86400 s, got " + o.duration);
  }
  cfg.hapticHz = parseNumber(o.hapticHz, "--haptic-hz");
  if (cfg.hapticHz < 100 || cfg.hapticHz > 10000) {
    throw InputError("--haptic-hz: must be 100..10000, got " + o.hapticHz);
  }
  cfg.collisionHz = parseNumber(o.collisionHz, "--collision-hz");
  if (cfg.collisionHz < 1 || cfg.collisionHz > 5000) {
    throw InputError("--collision-hz: must be 1..5000, got " + o.collisionHz);
  }
  cfg.tool.burrRadiusMm = parseNumber(o.radius, "--radius");
  if (cfg.tool.burrRadiusMm < 0.5 || cfg.tool.burrRadiusMm > 5) {
    throw InputError("--radius: must be 0.5..5 mm, got " + o.radius);
  }
  applyDrillOptions(o.drill, o.profiles, cfg);  // before the device: --burr sets the radius
  const double dmax = parseNumber(o.dmax, "--dmax");
  if (dmax != std::floor(dmax) || dmax < 0 || dmax > 20) {
    throw InputError("--dmax: must be an integer in 0..20, got " + o.dmax);
  }
  const int erosionThreads = parseThreads(o.threads, "--threads");
  double forceLimit = cfg.haptic.forceLimitN;
  if (!o.forceLimit.empty()) {
    forceLimit = parseNumber(o.forceLimit, "--force-limit");
    if (forceLimit <= 0 || forceLimit > 50) {
      throw InputError("--force-limit: must be in (0, 50] N, got " + o.forceLimit);
    }
    cfg.haptic.forceLimitN = forceLimit;
  }
  fs::path out, stats, record;
  if (!o.out.empty()) out = checkOutput(o.out, "--out", {".vtu"});
  if (!o.stats.empty()) stats = checkOutput(o.stats, "--stats", {".json"});
  if (!o.record.empty()) record = checkOutput(o.record, "--record", {".csv"});
  const fs::path recordSession = checkRecordSession(o.recordSession);

  const io::StructureInputs structureInputs = parseStructureInputs(o.structures);
  core::TetMesh mesh;
  // --mesh BONE.tdsession: the saved hierarchy (a carved bone, a drilled session) with its own
  // dMax and aMin, loaded as `tetdrill drill` loads it.
  std::optional<core::HierarchicalMesh> session;
  if (o.mesh == "cube12") {
    mesh = core::makeCube12(10.0);
    core::validateAndOrient(mesh, "cube12");
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(o.mesh, ec)) throw InputError("--mesh: '" + o.mesh + "' not found");
    if (core::lowerExtension(o.mesh) == ".tdsession") {
      render::SceneInput in = render::loadSceneInput(o.mesh);  // validated; InputError if corrupt
      if (!in.mesh) throw InputError("--mesh: '" + o.mesh + "' holds no tet mesh");
      session = std::move(in.mesh);
    } else {
      mesh = io::readTetMesh(o.mesh);
    }
  }
  std::unique_ptr<haptics::Device> device;
  withCliWording([&] {
    device = haptics::makeDevice(o.device, o.profiles, session ? session->rootMesh() : mesh,
                                 cfg.tool.burrRadiusMm, forceLimit);
  });
  // Outputs: staged under temporary names, renamed together after the run.
  StagedOutputs staged;
  haptics::RecordingDevice* recorder = nullptr;
  if (!record.empty()) {
    const fs::path recordTmp = staged.stage(record);
    auto rec = std::make_unique<haptics::RecordingDevice>(std::move(device), recordTmp.string());
    recorder = rec.get();
    device = std::move(rec);
  }
  std::vector<core::RecordedStep> recordedSteps;  // --record-session (collision thread)
  if (!recordSession.empty()) {
    cfg.onCollisionStep = [&recordedSteps](const haptics::CollisionStepInfo& step) {
      recordedSteps.push_back(haptics::recordedStep(step));
    };
  }
  // Structures at risk: the haptic loop reads one monitor (const, lock-free) for the virtual
  // fixture; the collision thread records distances and events in another.
  std::optional<core::StructureMonitor> monitor;
  std::size_t burrSteps = 0;
  if (!structureInputs.labelMap.empty()) {
    const auto list = io::loadStructures(structureInputs);
    monitor.emplace(list);
    if (!o.noFixture) cfg.structures = std::make_shared<const core::StructureMonitor>(list);
    cfg.onBurrStep = [&monitor, &burrSteps](const core::Capsule& burr) {
      monitor->observe(burrSteps++, burr);
    };
  }
  // The headless consumer takes every step's changed surface as a renderer would (so the
  // stats show what a GUI would get: "surfaces" published and dropped). Test hook:
  // TETDRILL_TEST_SURFACE_QUEUE=N gives the queue N entries and a consumer that takes 20 ms per
  // entry, a renderer far behind, which forces drops.
  std::uint64_t surfaceTriangles = 0;  // consumer thread, read after run()
  int slowConsumerMs = 0;
  if (const char* q = std::getenv("TETDRILL_TEST_SURFACE_QUEUE"); q != nullptr && *q != '\0') {
    cfg.stepSurfaceQueueCapacity = static_cast<std::size_t>(std::max(1L, std::atol(q)));
    slowConsumerMs = 20;
  }
  cfg.onStepSurface = [&surfaceTriangles,
                       slowConsumerMs](std::unique_ptr<haptics::StepSurface> step) {
    surfaceTriangles += step->triangles.size();
    if (slowConsumerMs > 0) std::this_thread::sleep_for(std::chrono::milliseconds(slowConsumerMs));
  };
  core::ErosionParams ep;
  ep.dMax = static_cast<int>(dmax);
  ep.threads = erosionThreads;
  std::optional<haptics::Simulator> simulator;
  withCliWording([&] {
    core::HierarchicalMesh hm =
        session ? std::move(*session) : core::HierarchicalMesh(std::move(mesh), ep);
    hm.setThreads(erosionThreads);  // a session's file does not hold it
    if (monitor) hm.setProtection(protectionFor(o.structures, *monitor));
    simulator.emplace(std::move(hm), *device, cfg);
  });
  haptics::Simulator& sim = *simulator;
  // Ctrl-C ends the run early; the outputs are still written.
  gRunning.store(&sim);
  auto previous = std::signal(SIGINT, onInterrupt);
  haptics::SimulationStats s;
  try {
    s = sim.run();
  } catch (...) {
    std::signal(SIGINT, previous);
    gRunning.store(nullptr);
    throw;
  }
  std::signal(SIGINT, previous);
  gRunning.store(nullptr);

  if (s.deviceLostEvents > 0) {
    std::cerr << "tetdrill: warning: the device was lost " << s.deviceLostEvents
              << " time(s) during the run; forces were zero meanwhile\n";
  }
  if (auto* hid = dynamic_cast<haptics::HidDevice*>(recorder != nullptr ? &recorder->inner()
                                                                        : device.get());
      hid != nullptr && hid->openFailures() > 0 && !hid->connected()) {
    std::cerr << "tetdrill: warning: a matching HID device was found but could not be opened "
                 "(permissions? install packaging/60-tetdrill-haptics.rules)\n";
  }
  if (s.deviceLostTicks == s.ticks && s.ticks > 0) {
    std::cerr << "tetdrill: warning: no data from device '" << o.device << "' during the run\n";
  }
  if (!out.empty()) io::writeSubTetsVtu(sim.mesh().remainingSubTets(), staged.stage(out));
  if (!stats.empty()) {
    auto j = nlohmann::ordered_json::parse(haptics::statsToJson(s));
    j["erosion_threads"] = erosionThreads;
    if (monitor) {
      j["virtual_fixture"] = !o.noFixture;
      const auto sj = structuresJson(*monitor);
      j["frame"] = sj["frame"];
      j["structures"] = sj["structures"];
      j["warning_events"] = sj["warning_events"];
      j["protect"] = o.structures.protect;
      addRemovedWithinMargin(j["structures"], sim.mesh(), *monitor);
    }
    staged.writeText(stats, j.dump(2) + "\n");
  }
  if (!recordSession.empty()) {
    writeSimulateRecording(staged.stage(recordSession), o.mesh, sim.mesh(), cfg, s.forceLimitN,
                           o.structures, structureInputs, std::move(recordedSteps),
                           monitor ? &*monitor : nullptr);
  }
  staged.commit();
  std::cout << "simulate: " << s.ticks << " haptic ticks at " << s.achievedHz << " Hz (target "
            << s.targetHz << "), period p99 " << s.periodUs.p99 << " us, tick p99 " << s.tickUs.p99
            << " us; " << s.collisionSteps << " collision steps; max force " << s.maxForceN
            << " N (limit " << s.forceLimitN << " N); " << s.erosionEvents << " erosion events, "
            << s.removedVolumeMm3 << " mm^3 removed\n";
  printDrillSummary(s, "simulate");
  if (monitor) printStructureSummary(*monitor, "simulate");
  if (monitor && o.structures.protect) printProtectionSummary(*monitor, "simulate");
}

}  // namespace

void addSimulateCommand(CLI::App& app) {
  auto opts = std::make_shared<SimulateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "simulate", "Real-time drilling with haptic, collision and consumer threads (paper §3)");
  cmd->add_option("--mesh", opts->mesh,
                  "cube12 (the paper's 12-tet cube, side 10 mm), FILE.vtu or BONE.tdsession (a "
                  "saved session, e.g. from tetdrill mesh CT -o BONE.tdsession; its own dMax and "
                  "aMin apply)")
      ->required();
  cmd->add_option("--device", opts->device,
                  "scripted:PATH.csv (t,x,y,z[,dx,dy,dz][,buttons]), virtual, hid or hid:VID:PID")
      ->required();
  cmd->add_option(
      "--duration", opts->duration,
      "Seconds to run (default: the script's length; 5 s for other devices); Ctrl-C ends early");
  cmd->add_option("--haptic-hz", opts->hapticHz, "Haptic loop rate, 100..10000 (default 1000)");
  cmd->add_option("--collision-hz", opts->collisionHz,
                  "Collision/erosion loop rate cap, 1..5000 (default 250)");
  cmd->add_option("--radius", opts->radius, "Burr radius, 0.5..5 mm (default 2)");
  cmd->add_option("--dmax", opts->dmax, "Deepest refinement level, 0..20 (default 5)");
  cmd->add_option("--threads", opts->threads,
                  "Erosion threads of the collision loop, auto or 1..64 (default auto: 2 with at "
                  "least 4 hardware threads, else 1); the result is the same for any count");
  cmd->add_option("--force-limit", opts->forceLimit,
                  "Force limit in N (default 3; never above the device's own)");
  cmd->add_option("--profiles", opts->profiles, "Folder of HID device profiles (*.json)");
  cmd->add_option("--record", opts->record, "Write every device sample to this CSV");
  cmd->add_option("-o,--out", opts->out, "Remaining sub-tets after the run (.vtu)");
  cmd->add_option("--stats", opts->stats, "Loop timing and erosion statistics (.json)");
  addStructureOptions(cmd, opts->structures);
  addRecordSessionOption(cmd, opts->recordSession);
  addDrillOptions(cmd, opts->drill);
  cmd->add_flag("--no-fixture", opts->noFixture,
                "With --structures: no repulsive force inside the margins (distances only)");
  cmd->callback([opts] { runSimulate(*opts); });
}

}  // namespace tetdrill::cli
