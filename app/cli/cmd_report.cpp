// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill report SESSION|REC --out report.html [--json report.json]`: the surgeon's report of a
// recorded session (replayed to its final mesh) or of a GUI session file (its drilled mesh and
// the capsules that cut it; no times or forces). Numbers: report_metrics.h; page: report_html.h;
// pictures: the offscreen renderer of `tetdrill render`.
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "render_cli.h"
#include "replay_support.h"
#include "report_html.h"
#include "report_metrics.h"
#include "session_record.h"
#include "structure_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/vec3.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/recorded_mesh.h"
#include "tetdrill/render/session.h"

namespace tetdrill::cli {

namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string input;
  std::string out;
  std::string json;
  std::string mesh;
  std::string threshold = "2";
  std::string backend = "auto";
  bool noPictures = false;
  StructureCliOptions structures;
};

/// What a report is made from: a recording (steps with times) or a session (capsules only).
struct ReportSource {
  core::Recording rec;
  ReportAvailability available;
  std::optional<core::HierarchicalMesh> mesh;  ///< final state
  std::optional<core::StructureMonitor> monitor;
  ReportContext ctx;
  /// The capsules that shade the pictures: what each step really cut (a recording's replay, a
  /// session's capsules).
  std::vector<core::Capsule> cut;
};

bool startsWith(const fs::path& file, const std::string& magic) {
  std::ifstream in(file, std::ios::binary);
  std::string head(magic.size(), '\0');
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  return in.gcount() == static_cast<std::streamsize>(magic.size()) && head == magic;
}

ReportSource fromRecording(const ReportOptions& o) {
  ReportSource src;
  const fs::path file(o.input);
  src.rec = core::readRecording(file);
  src.available.forces = src.rec.header.forces;
  src.mesh.emplace(render::loadRecordedMesh(file, src.rec.header, o.mesh));
  src.monitor = recordedStructures(file, src.rec.header, o.structures, *src.mesh);
  ReplayOutcome r = replaySteps(src.rec, *src.mesh, src.monitor ? &*src.monitor : nullptr);
  src.cut = std::move(r.cutCapsules);
  src.ctx.inputKind = "recording";
  src.ctx.source = src.rec.header.source;
  src.ctx.mesh = o.mesh.empty() ? src.rec.header.mesh : o.mesh;
  if (r.mismatchedSteps > 0 || !r.fragmentsMatch) {
    src.ctx.notes.push_back("The replay removed another volume than recorded at " +
                            std::to_string(r.mismatchedSteps) +
                            " step(s): the pictures and per-label volumes are the replay's.");
  }
  if (!src.available.forces) {
    src.ctx.notes.push_back("Forces: not available (a " + src.rec.header.source +
                            " recording has none: kinematic drilling).");
  }
  return src;
}

ReportSource fromSession(const ReportOptions& o) {
  ReportSource src;
  if (!o.mesh.empty()) throw InputError("--mesh: a session file holds its own mesh");
  render::Session session = render::loadSession(o.input);
  src.available = {false, false, false};
  src.rec.header.source = "gui";
  src.rec.header.mesh = session.settings.source;
  for (const core::Capsule& c : session.erodedCapsules) {
    src.rec.steps.push_back(kinematicStep(c, 0.0, 0.0));
  }
  src.cut = session.erodedCapsules;
  if (wantsStructures(o.structures)) {
    src.monitor.emplace(io::loadStructures(parseStructureInputs(o.structures)));
    for (std::size_t i = 0; i < src.rec.steps.size(); ++i) {
      src.monitor->observe(i, src.rec.steps[i].burr);
    }
  }
  src.mesh.emplace(std::move(session.mesh));
  src.ctx.inputKind = "session";
  src.ctx.source = "gui session";
  src.ctx.mesh =
      session.settings.source.empty() ? "(not named in the session)" : session.settings.source;
  src.ctx.notes.push_back(
      "A session file (.tdsession) holds the drilled mesh and the capsules that cut it, but no "
      "times, forces or per-step volumes: duration, force, time inside the margins and the plots "
      "over time are not available; steps are the cutting capsules in order, and the path length "
      "is theirs. Record the session (.tdrec) for those.");
  if (!src.monitor) {
    src.ctx.notes.push_back("Structures: a session file names none; give --structures.");
  }
  return src;
}

/// The axis view onto where drilling began: the preset whose camera direction best matches the
/// direction from the mesh's centre to the first cut (the entry of the cavity).
render::CameraPreset cavityView(const ReportSource& src) {
  const core::TetMesh& r = src.mesh->rootMesh();
  core::Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (std::uint32_t i = 0; i < r.numPoints(); ++i) {
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], r.point(i)[k]);
      hi[k] = std::max(hi[k], r.point(i)[k]);
    }
  }
  const core::RecordedStep* first = nullptr;
  for (const core::RecordedStep& s : src.rec.steps) {
    const bool cut =
        src.available.stepVolumes ? s.removedMm3 > 0 : s.erosion != core::StepErosion::None;
    if (cut) {
      first = &s;
      break;
    }
  }
  if (first == nullptr) return render::CameraPreset::kFront;
  const core::Vec3 d = core::sub(first->burr.a, core::mid(lo, hi));
  struct P {
    render::CameraPreset p;
    core::Vec3 dir;
  };
  const P presets[] = {
      {render::CameraPreset::kFront, {0, -1, 0}}, {render::CameraPreset::kBack, {0, 1, 0}},
      {render::CameraPreset::kLeft, {1, 0, 0}},   {render::CameraPreset::kRight, {-1, 0, 0}},
      {render::CameraPreset::kTop, {0, 0, 1}},    {render::CameraPreset::kBottom, {0, 0, -1}}};
  P best = presets[0];
  for (const P& p : presets) {
    if (core::dot(p.dir, d) > core::dot(best.dir, d)) best = p;
  }
  return best.p;
}

std::vector<ReportPicture> renderPictures(const ReportSource& src, render::RenderBackend backend,
                                          const fs::path& outDir) {
  render::BoneScene scene;
  // What the steps really cut (a budget-limited device step: thinner than its burr).
  if (src.cut.size() <= 4000) {  // shading the cuts costs per capsule; a long session: plain bone
    for (const core::Capsule& c : src.cut) scene.addErodedCapsule(c);
  }
  scene.setMesh(*src.mesh);
  if (scene.triangleCount() == 0) return {};
  std::vector<ReportPicture> out;
  const render::CameraPreset view = cavityView(src);
  const std::pair<render::CameraPreset, std::string> shots[] = {
      {render::CameraPreset::kIso, "drilled bone, iso view"},
      {view, "drilled bone, axis view onto the first cut"}};
  for (const auto& [preset, caption] : shots) {
    scene.applyCamera(preset);
    const render::RgbImage img = render::renderOffscreen(scene, 640, 480, backend);
    // writePng is the one PNG writer (atomic); its bytes go into the page.
    const fs::path tmp = outDir / (".tetdrill-report-" + std::to_string(::getpid()) + "-" +
                                   std::to_string(out.size()) + ".png");
    render::writePng(img, tmp);
    std::ifstream in(tmp, std::ios::binary);
    std::ostringstream bytes;
    bytes << in.rdbuf();
    in.close();
    std::error_code ec;
    fs::remove(tmp, ec);
    out.push_back({caption, bytes.str()});
  }
  return out;
}

nlohmann::ordered_json reportJson(const ReportSource& src, const ReportMetrics& m,
                                  const std::vector<ReportPicture>& pictures,
                                  const ReportPlots& plots, const std::string& input) {
  nlohmann::ordered_json j;
  j["units"] = {{"length", "mm"}, {"volume", "mm3"}, {"time", "s"}, {"force", "N"}};
  j["frame"] = "mesh frame (LPS mm for meshes made from a CT)";
  j["input"] = input;
  j["input_kind"] = src.ctx.inputKind;
  j["source"] = src.ctx.source;
  j["mesh"] = src.ctx.mesh;
  j["available"] = {{"times", m.available.times},
                    {"forces", m.available.forces},
                    {"step_volumes", m.available.stepVolumes}};
  j["steps"] = m.steps;
  j["duration_s"] = m.available.times ? nlohmann::ordered_json(m.durationS) : nullptr;
  j["start_s"] = m.startS;
  j["path_length_mm"] = m.pathLengthMm;
  j["initial_volume_mm3"] = m.initialVolumeMm3;
  j["removed_volume_mm3"] = m.removedMm3;
  nlohmann::ordered_json labels = nlohmann::ordered_json::array();
  for (const LabelVolume& l : m.byLabel) {
    labels.push_back(
        {{"label", l.label}, {"initial_mm3", l.initialMm3}, {"removed_mm3", l.removedMm3}});
  }
  j["removed_by_label"] = labels;
  if (m.available.forces) {
    nlohmann::ordered_json f;
    f["max_n"] = m.maxForceN;
    f["mean_n"] = m.meanForceN;
    f["excessive_threshold_n"] = m.excessiveForceN;
    f["excessive_time_s"] =
        m.available.times ? nlohmann::ordered_json(m.excessiveForceTimeS) : nullptr;
    j["force"] = f;
  } else {
    j["force"] = nullptr;
  }
  nlohmann::ordered_json st = nlohmann::ordered_json::array();
  for (const StructureReport& s : m.structures) {
    nlohmann::ordered_json e;
    e["name"] = s.name;
    e["label"] = s.label;
    e["margin_mm"] = s.marginMm;
    if (s.measured) {
      e["closest_approach"] = {
          {"distance_mm", s.closestMm},
          {"step", s.closestStep},
          {"time_s", m.available.times ? nlohmann::ordered_json(s.closestTimeS) : nullptr},
          {"burr_centre_mm", s.closestBurrCentre},
          {"closest_point_mm", s.closestPoint}};
    }
    e["time_inside_margin_s"] =
        m.available.times ? nlohmann::ordered_json(s.timeInsideMarginS) : nullptr;
    e["removed_within_margin_mm3"] = s.removedWithinMarginMm3;
    st.push_back(e);
  }
  j["structures"] = st;
  nlohmann::ordered_json ev = nlohmann::ordered_json::array();
  for (const core::RecordedEvent& e : m.events) {
    ev.push_back({{"step", e.step},
                  {"time_s", m.available.times && e.step < m.timesS.size()
                                 ? nlohmann::ordered_json(m.timesS[e.step])
                                 : nullptr},
                  {"structure", e.structure},
                  {"level", core::warningLevelName(e.level)},
                  {"previous", core::warningLevelName(e.previous)},
                  {"distance_mm", e.distanceMm}});
  }
  j["warning_events"] = ev;
  nlohmann::ordered_json pics = nlohmann::ordered_json::array();
  for (const ReportPicture& p : pictures)
    pics.push_back({{"caption", p.caption}, {"png_bytes", p.png.size()}});
  j["pictures"] = pics;
  j["plots"] = {{"distance", !plots.distance.empty()},
                {"force", !plots.force.empty()},
                {"removed", !plots.removed.empty()}};
  j["notes"] = src.ctx.notes;
  return j;
}

void runReport(const ReportOptions& o) {
  fs::path html, json;
  const std::string ext = core::lowerExtension(o.out);
  if (ext == ".json") {
    json = checkOutput(o.out, "--out", {".json"});
  } else {
    html = checkOutput(o.out, "--out", {".html", ".htm"});
  }
  if (!o.json.empty()) {
    if (!json.empty()) throw InputError("--json: --out is already the JSON report");
    json = checkOutput(o.json, "--json", {".json"});
  }
  requireDistinct({html, json});
  const double threshold = parseNumber(o.threshold, "--force-threshold");
  if (!(threshold > 0)) throw InputError("--force-threshold: must be > 0 N, got " + o.threshold);
  const render::RenderBackend backend = parseBackend(o.backend);
  std::error_code ec;
  if (!fs::is_regular_file(o.input, ec)) {
    throw InputError("report: '" + o.input + "' not found");
  }
  const bool session = core::lowerExtension(o.input) == render::kSessionExtension ||
                       startsWith(o.input, "TETDRILL-SESSION");
  if (!session && !startsWith(o.input, "TETDRILL-RECORDING")) {
    throw InputError(o.input + ": neither a recording (.tdrec) nor a session (.tdsession)");
  }
  ReportSource src = session ? fromSession(o) : fromRecording(o);
  src.ctx.input = o.input;
  if (src.monitor) {
    src.rec.events.clear();
    addMonitorEvents(src.rec, *src.monitor);  // as measured now (structures may be given anew)
  }
  const ReportMetrics m = computeReport(src.rec, src.available, *src.mesh,
                                        src.monitor ? &*src.monitor : nullptr, threshold);
  src.ctx.notes.push_back(
      "Time: a step covers the interval from the previous step's time to its own; a step's force "
      "and distances hold over that interval (time inside a margin, time with excessive force). "
      "Excessive force: |F| > " +
      o.threshold + " N (--force-threshold).");
  src.ctx.notes.push_back(
      "Drilled within a margin: the part of the removed sub-tets (the final mesh's erased leaves) "
      "where the structure's distance field is below its margin, as `drill --stats` measures "
      "it (removed_within_margin_mm3: each sub-tet straddling the margin subdivided 4 times).");
  src.ctx.notes.push_back(
      "Per bone label: the root tets' material (`tetdrill mesh --structures --bone-labels` "
      "writes each tet's bone label; 0 is bone found by the HU threshold alone, or a mesh "
      "without labels).");
  const fs::path outDir = (html.empty() ? json : html).parent_path();
  const std::vector<ReportPicture> pictures =
      o.noPictures ? std::vector<ReportPicture>{}
                   : renderPictures(src, backend, outDir.empty() ? fs::path(".") : outDir);
  const ReportPlots plots = reportPlots(m);
  StagedOutputs staged;
  if (!html.empty()) staged.writeText(html, reportHtml(src.ctx, m, pictures, plots));
  if (!json.empty()) {
    staged.writeText(json, reportJson(src, m, pictures, plots, o.input).dump(2) + "\n");
  }
  staged.commit();
  std::cerr << "tetdrill report: " << m.steps << " step(s), removed " << m.removedMm3
            << " mm3; wrote " << (html.empty() ? "" : html.string())
            << (html.empty() || json.empty() ? "" : ", ") << (json.empty() ? "" : json.string())
            << "\n";
}

}  // namespace

void addReportCommand(CLI::App& app) {
  auto opts = std::make_shared<ReportOptions>();
  CLI::App* cmd = app.add_subcommand(
      "report",
      "The surgeon's report of a recorded session (.tdrec) or a GUI session (HTML, JSON)");
  cmd->add_option("input", opts->input, "REC.tdrec or SESSION.tdsession")->required();
  cmd->add_option("--out", opts->out, "Report: .html (self-contained page) or .json")->required();
  cmd->add_option("--json", opts->json, "Also the numbers as JSON (with an .html --out)");
  cmd->add_option("--mesh", opts->mesh, "Mesh for a recording instead of the one it names");
  cmd->add_option("--force-threshold", opts->threshold,
                  "Excessive force above this, N (default 2)");
  cmd->add_option("--backend", opts->backend,
                  "OpenGL context of the pictures: " + render::renderBackendNames());
  cmd->add_flag("--no-pictures", opts->noPictures, "No rendered pictures (no OpenGL needed)");
  addStructureOptions(cmd, opts->structures);
  cmd->callback([opts] { withCliWording([&] { runReport(*opts); }); });
}

}  // namespace tetdrill::cli
