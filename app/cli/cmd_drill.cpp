// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill drill`: kinematic erosion of a tet mesh by a spherical burr (paper §3.2), headless.
// Every input is validated before any work; outputs go to temporary files that are renamed into
// place only when all of them were written, so a failure leaves no output file behind.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "burr_options.h"
#include "cli_support.h"
#include "commands.h"
#include "session_record.h"
#include "structure_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/session.h"

namespace tetdrill::cli {

namespace {

namespace fs = std::filesystem;

/// Raw option text; numbers are parsed by us so that every problem is one InputError (exit 2).
struct DrillOptions {
  std::string mesh;
  std::string path;
  std::string at;
  std::string radius;
  std::string dmax = "5";
  std::string amin = "0";
  std::string out;
  std::string surface;
  std::string smoothSurface;
  std::string stats;
  std::string minFragment = "0";
  std::string threads = "auto";
  StructureCliOptions structures;
  std::string recordSession;
  std::string burr;   ///< --burr TYPE:MM (burr_options.h)
  std::string burrs;  ///< --burrs DIR
};

/// Validated parameters of one run.
struct DrillJob {
  std::string meshName;
  core::TetMesh mesh;
  /// --mesh BONE.tdsession: the saved hierarchy (a carved bone, a drilled session), with its own
  /// dMax and aMin.
  std::optional<core::HierarchicalMesh> session;
  std::vector<core::Capsule> capsules;
  double radius = 0.0;
  std::string burr;  ///< --burr's id ("cutting:4"), "" without
  core::ErosionParams params;
  double minFragment = 0.0;
  fs::path out, surface, smoothSurface, stats;
  /// --mesh BONE.tdsession: the capsules that cut it before (for --smooth-surface).
  std::vector<core::Capsule> sessionCapsules;
  io::StructureInputs structures;
  fs::path record;                   // --record-session
  std::vector<double> stepTimes;     // s, per capsule (empty with --at)
  std::vector<core::Vec3> stepAxes;  // the shaft per capsule (empty: the path has no axis columns)
  double startS = 0.0;
  /// Wall time to read --mesh (a session: its whole load, with the check of its visible bits);
  /// runDrill adds the hierarchy's construction from a plain mesh.
  double loadUs = 0.0;
};

double microsecondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
}

DrillJob validate(const DrillOptions& o) {
  DrillJob job;
  // --burr gives the radius unless --radius is given too: --radius wins (drill erodes
  // kinematically, so the burr's cutting efficiency and friction do not apply here).
  if (!o.burrs.empty() && o.burr.empty()) throw InputError("--burrs: needs --burr");
  if (o.radius.empty() && o.burr.empty()) throw InputError("give --radius MM or --burr TYPE:MM");
  if (!o.burr.empty()) {
    const haptics::Burr burr = findCliBurr(o.burr, o.burrs);
    job.burr = burr.id();
    job.radius = burr.radiusMm();
  }
  if (!o.radius.empty()) {
    job.radius = parseNumber(o.radius, "--radius");
    if (job.radius <= 0) throw InputError("--radius: must be > 0 mm, got " + o.radius);
  }
  const double dmax = parseNumber(o.dmax, "--dmax");
  if (dmax != std::floor(dmax) || dmax < 0 || dmax > 20) {
    throw InputError("--dmax: must be an integer in 0..20, got " + o.dmax);
  }
  job.params.dMax = static_cast<int>(dmax);
  job.params.aMin = parseNumber(o.amin, "--amin");
  if (job.params.aMin < 0) throw InputError("--amin: must be >= 0 mm^2, got " + o.amin);
  job.params.threads = parseThreads(o.threads, "--threads");
  job.minFragment = parseNumber(o.minFragment, "--min-fragment");
  if (job.minFragment < 0) {
    throw InputError("--min-fragment: must be >= 0 mm^3, got " + o.minFragment);
  }
  if (o.path.empty() == o.at.empty()) {
    throw InputError("give exactly one of --path PATH.csv and --at X,Y,Z");
  }
  if (o.out.empty() && o.surface.empty() && o.smoothSurface.empty()) {
    throw InputError("give at least one of --out, --surface and --smooth-surface");
  }
  if (!o.out.empty()) job.out = checkOutput(o.out, "--out", {".vtu"});
  if (!o.surface.empty()) job.surface = checkOutput(o.surface, "--surface", {".vtp", ".stl"});
  if (!o.smoothSurface.empty()) {
    job.smoothSurface = checkOutput(o.smoothSurface, "--smooth-surface", {".vtp", ".stl"});
  }
  if (!o.stats.empty()) job.stats = checkOutput(o.stats, "--stats", {".json"});
  job.record = checkRecordSession(o.recordSession);
  requireDistinct({job.out, job.surface, job.smoothSurface, job.stats, job.record});

  job.structures = parseStructureInputs(o.structures);
  // The tool first (cheap), then the mesh.
  if (!o.at.empty()) {
    const core::Vec3 c = parsePoint(o.at, "--at");
    job.capsules.push_back({c, c, job.radius});
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(o.path, ec)) throw InputError("--path: '" + o.path + "' not found");
    const auto placements = core::readToolPathCsv(o.path);
    // Capsules erode exactly, so splitting only bounds the work per step; nothing is skipped.
    job.capsules = core::sweepCapsules(placements, job.radius, job.radius);
    job.stepTimes = core::sweepCapsuleTimes(placements, job.radius);
    job.stepAxes = core::sweepCapsuleAxes(placements, job.radius);
    job.startS = placements.front().t;
  }
  job.meshName = o.mesh;
  const auto loadStart = std::chrono::steady_clock::now();
  if (o.mesh == "cube12") {
    job.mesh = core::makeCube12(10.0);
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(o.mesh, ec)) {
      throw InputError("--mesh: '" + o.mesh + "' is neither cube12 nor an existing file");
    }
    const std::string ext = core::lowerExtension(o.mesh);
    if (ext == ".tdsession") {
      render::SceneInput in = render::loadSceneInput(o.mesh);  // validated; InputError if corrupt
      if (!in.mesh) throw InputError("--mesh: '" + o.mesh + "' holds no tet mesh");
      job.session = std::move(in.mesh);
      job.sessionCapsules = std::move(in.erodedCapsules);
      const int nThreads = job.params.threads;
      job.session->setThreads(nThreads);
      job.params = job.session->params();
      job.loadUs = microsecondsSince(loadStart);
      return job;
    }
    if (ext != ".vtu" && ext != ".vtk") {
      throw InputError("--mesh: '" + o.mesh +
                       "' must be cube12, a .vtu, a .vtk or a .tdsession file");
    }
    job.mesh = io::readTetMesh(o.mesh);  // validated and oriented
  }
  job.loadUs = microsecondsSince(loadStart);
  return job;
}

void runDrill(const DrillOptions& o) {
  DrillJob job = validate(o);
  const auto buildStart = std::chrono::steady_clock::now();
  core::HierarchicalMesh hm = job.session ? std::move(*job.session)
                                          : core::HierarchicalMesh(std::move(job.mesh), job.params);
  job.loadUs += microsecondsSince(buildStart);
  std::cerr << "tetdrill drill: " << hm.rootMesh().numTets() << " root tets, "
            << job.capsules.size() << " tool step(s), radius " << job.radius << " mm, dMax "
            << job.params.dMax << "\n";
  // Structures at risk: distance fields built once, each step measured before it erodes.
  std::optional<core::StructureMonitor> monitor;
  if (!job.structures.labelMap.empty()) {
    monitor.emplace(io::loadStructures(job.structures));
    std::cerr << "tetdrill drill: " << monitor->structures().size() << " structure(s) at risk\n";
    hm.setProtection(protectionFor(o.structures, *monitor));
  }
  std::uint64_t keptLeaves = 0;  // --protect: leaves the margins kept, summed over steps

  std::vector<double> stepUs;
  stepUs.reserve(job.capsules.size());
  std::vector<double> visited;  // per step: nodes the walk tested (incremental erosion skips)
  visited.reserve(job.capsules.size());
  std::optional<core::Recording> rec;  // --record-session
  if (!job.record.empty()) {
    rec.emplace();
    rec->header =
        recordingHeader("drill", job.meshName, hm, job.radius, o.structures, job.structures);
    rec->header.minFragmentMm3 = job.minFragment;
    rec->header.burr = job.burr;
    rec->header.startS = job.startS;
  }
  const std::size_t report = std::max<std::size_t>(1, job.capsules.size() / 10);
  for (std::size_t i = 0; i < job.capsules.size(); ++i) {
    if (monitor) monitor->observe(i, job.capsules[i]);
    const auto t0 = std::chrono::steady_clock::now();
    const core::StepResult step = hm.erode(job.capsules[i]);
    const auto t1 = std::chrono::steady_clock::now();
    stepUs.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    visited.push_back(static_cast<double>(step.visitedNodes));
    keptLeaves += step.protectedLeaves;
    if (job.capsules.size() > 20 && (i + 1) % report == 0) {
      std::cerr << "  step " << (i + 1) << "/" << job.capsules.size() << "\n";
    }
    if (rec) {
      const double t = i < job.stepTimes.size() ? job.stepTimes[i] : job.startS;
      rec->steps.push_back(kinematicStep(job.capsules[i], t, step.removedVolumeMm3));
      if (i < job.stepAxes.size()) rec->steps.back().axis = job.stepAxes[i];
    }
  }
  core::StepResult chips;
  const core::FragmentReport frags = hm.fragments(job.minFragment, &chips);

  const double initial = hm.initialVolumeMm3();
  const double remaining = hm.remainingVolumeMm3();
  const core::HierarchyStats st = hm.stats();
  std::vector<double> sorted = stepUs;
  std::sort(sorted.begin(), sorted.end());

  nlohmann::ordered_json j;
  j["units"] = {{"length", "mm"}, {"volume", "mm3"}, {"time", "us"}, {"density", "HU"}};
  nlohmann::ordered_json params;
  params["mesh"] = job.meshName;
  if (!o.at.empty()) {
    params["at"] = job.capsules.front().a;
  } else {
    params["path"] = o.path;
  }
  params["radius_mm"] = job.radius;
  if (!job.burr.empty()) params["burr"] = job.burr;
  params["dmax"] = job.params.dMax;
  params["amin_mm2"] = job.params.aMin;
  params["min_fragment_mm3"] = job.minFragment;
  params["threads"] = job.params.threads;
  j["parameters"] = params;
  j["initial_volume_mm3"] = initial;
  j["removed_volume_mm3"] = initial - remaining;
  j["remaining_volume_mm3"] = remaining;
  j["nodes"] = st.nodes;
  j["leaves"] = st.leaves;
  j["live_leaves"] = st.liveLeaves;
  j["visible_faces"] = st.visibleFaces;
  j["bytes"] = st.bytes;
  j["bytes_per_node"] = st.bytesPerNode;
  j["mesh_load_us"] = job.loadUs;
  j["steps"] = stepUs.size();
  // "median" is the old spelling of p50, kept as an alias for one release (doc/03-formats.md).
  const double p50 = core::percentileOfSorted(sorted, 0.5);
  j["step_us"] = {{core::percentileKey(0.5), p50},
                  {core::percentileKey(0.99), core::percentileOfSorted(sorted, 0.99)},
                  {"max", sorted.empty() ? 0.0 : sorted.back()},
                  {"median", p50}};
  std::sort(visited.begin(), visited.end());
  j["visited_nodes"] = {{core::percentileKey(0.5), core::percentileOfSorted(visited, 0.5)},
                        {core::percentileKey(0.99), core::percentileOfSorted(visited, 0.99)},
                        {"median", core::percentileOfSorted(visited, 0.5)}};
  j["fragments"] = {{"count", frags.volumesMm3.size()},
                    {"volumes_mm3", frags.volumesMm3},
                    {"deleted_volume_mm3", chips.removedVolumeMm3}};

  if (monitor) {
    const auto sj = structuresJson(*monitor);
    j["frame"] = sj["frame"];
    j["structures"] = sj["structures"];
    j["warning_events"] = sj["warning_events"];
    j["protect"] = o.structures.protect;
    addRemovedWithinMargin(j["structures"], hm, *monitor);
  }

  // Everything to temporaries, then renamed: no half-written set of outputs on failure.
  StagedOutputs staged;
  if (!job.out.empty()) io::writeSubTetsVtu(hm.remainingSubTets(), staged.stage(job.out));
  if (!job.surface.empty()) io::writeSurface(hm.visibleSurface(), staged.stage(job.surface));
  if (!job.smoothSurface.empty()) {
    // The true cut surface (issue 16): every capsule that cut this mesh, a session's first.
    std::vector<core::Capsule> cut = job.sessionCapsules;
    cut.insert(cut.end(), job.capsules.begin(), job.capsules.end());
    core::SmoothSurfaceStats ss;
    io::writeSurface(core::smoothSurface(hm, cut, {}, &ss), staged.stage(job.smoothSurface));
    j["smooth_surface"] = {{"moved_vertices", ss.movedVertices},
                           {"rim_vertices", ss.rimVertices},
                           {"folded_after_projection", ss.flippedAfterMove},
                           {"folded_at_end", ss.flippedAtEnd},
                           {"added_triangles", ss.addedTriangles},
                           {"self_contacts_before_separation", ss.offendingBefore},
                           {"self_contacts_at_end", ss.offendingAtEnd},
                           {"vertices_moved_back", ss.relaxedVertices}};
  }
  if (rec) {
    rec->hasFragments = true;
    rec->fragmentsRemovedMm3 = chips.removedVolumeMm3;
    if (monitor) addMonitorEvents(*rec, *monitor);
    core::writeRecording(staged.stage(job.record), *rec);
  }
  if (!job.stats.empty()) staged.writeText(job.stats, j.dump(2) + "\n");
  staged.commit();
  std::cerr << "tetdrill drill: removed " << (initial - remaining) << " of " << initial << " mm3; "
            << st.nodes << " nodes, " << st.visibleFaces << " visible faces, "
            << frags.volumesMm3.size() << " fragment(s); median step " << p50 << " us\n";
  if (monitor) printStructureSummary(*monitor, "drill");
  if (monitor && o.structures.protect) {
    printProtectionSummary(*monitor, "drill", static_cast<long long>(keptLeaves));
  }
  std::string wrote;
  for (const fs::path& f : {job.out, job.surface, job.smoothSurface, job.stats, job.record}) {
    if (!f.empty()) wrote += (wrote.empty() ? "" : ", ") + f.string();
  }
  std::cerr << "tetdrill drill: wrote " << wrote << "\n";
}

}  // namespace

void addDrillCommand(CLI::App& app) {
  auto opts = std::make_shared<DrillOptions>();
  CLI::App* cmd = app.add_subcommand(
      "drill", "Erode a tet mesh with a spherical burr (sub-tetrahedral erosion, paper §3.2)");
  cmd->add_option("--mesh", opts->mesh,
                  "cube12 (the paper's 12-tet cube, side 10 mm), FILE.vtu or BONE.tdsession (a "
                  "saved session, e.g. mesh --carve; its own dMax and aMin apply)")
      ->required();
  cmd->add_option("--path", opts->path,
                  "Tool path CSV: header t,x,y,z[,radius][,dx,dy,dz | qw,qx,qy,qz] (s, mm; the "
                  "shaft as in device scripts)");
  cmd->add_option("--at", opts->at, "One placement X,Y,Z (mm)");
  cmd->add_option("--radius", opts->radius,
                  "Burr radius (mm), > 0; overrides the radius of --burr (one of the two is "
                  "needed)");
  cmd->add_option("--burr", opts->burr,
                  "Burr from the catalogue, TYPE:DIAMETER_MM (cutting:1..6, diamond:1..6): its "
                  "radius (unless --radius is given), and its id in the stats and recording");
  addBurrsOption(cmd, opts->burrs);
  cmd->add_option("--dmax", opts->dmax, "Deepest refinement level, 0..20 (default 5)");
  cmd->add_option("--amin", opts->amin, "Do not refine faces below this area (mm^2; default 0)");
  cmd->add_option(
      "-o,--out", opts->out,
      "Remaining sub-tets (.vtu); optional when --surface or --smooth-surface is given");
  cmd->add_option("--surface", opts->surface,
                  "Visible surface, exact sub-tet faces (.vtp or .stl)");
  cmd->add_option("--smooth-surface", opts->smoothSurface,
                  "True cut surface: cut vertices on the swept capsules, closed (.vtp or .stl)");
  cmd->add_option("--stats", opts->stats, "Statistics (.json)");
  cmd->add_option("--min-fragment", opts->minFragment,
                  "Delete loose fragments smaller than this (mm^3; default 0: keep all)");
  cmd->add_option("--threads", opts->threads,
                  "Erosion threads, auto or 1..64 (default auto: 2 with at least 4 hardware "
                  "threads, else 1); the result is the same for any count");
  addStructureOptions(cmd, opts->structures);
  addRecordSessionOption(cmd, opts->recordSession);
  cmd->callback([opts] { runDrill(*opts); });
}

}  // namespace tetdrill::cli
