// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill drill`: kinematic erosion of a tet mesh by a spherical burr (paper §3.2), headless.
// Every input is validated before any work; outputs go to temporary files that are renamed into
// place only when all of them were written, so a failure leaves no output file behind.
#include <unistd.h>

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

#include "commands.h"
#include "structure_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/core/tool_path.h"
#include "tetdrill/io/mesh_files.h"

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
  std::string stats;
  std::string minFragment = "0";
  StructureCliOptions structures;
};

/// Validated parameters of one run.
struct DrillJob {
  std::string meshName;
  core::TetMesh mesh;
  std::vector<core::Capsule> capsules;
  double radius = 0.0;
  core::ErosionParams params;
  double minFragment = 0.0;
  fs::path out, surface, stats;
  io::StructureInputs structures;
};

double parseNumber(const std::string& text, const std::string& option) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0') {
    throw InputError(option + ": '" + text + "' is not a number");
  }
  if (!std::isfinite(v)) throw InputError(option + ": '" + text + "' is not a finite number");
  return v;
}

core::Vec3 parsePoint(const std::string& text) {
  core::Vec3 p{};
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t comma = text.find(',', start);
    const bool last = k == 2;
    if (last != (comma == std::string::npos)) {
      throw InputError("--at: '" + text + "' is not X,Y,Z (three comma-separated numbers)");
    }
    p[k] = parseNumber(text.substr(start, last ? std::string::npos : comma - start), "--at");
    start = comma + 1;
  }
  return p;
}

std::string lowerExtension(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  return e;
}

fs::path checkOutput(const std::string& file, const std::string& option,
                     const std::vector<std::string>& extensions) {
  const fs::path p(file);
  const std::string ext = lowerExtension(p);
  if (std::find(extensions.begin(), extensions.end(), ext) == extensions.end()) {
    std::string list;
    for (const auto& e : extensions) list += (list.empty() ? "" : " or ") + e;
    throw InputError(option + ": '" + file + "' must end in " + list);
  }
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(option + ": folder '" + dir.string() + "' does not exist");
  }
  return p;
}

DrillJob validate(const DrillOptions& o) {
  DrillJob job;
  job.radius = parseNumber(o.radius, "--radius");
  if (job.radius <= 0) throw InputError("--radius: must be > 0 mm, got " + o.radius);
  const double dmax = parseNumber(o.dmax, "--dmax");
  if (dmax != std::floor(dmax) || dmax < 0 || dmax > 20) {
    throw InputError("--dmax: must be an integer in 0..20, got " + o.dmax);
  }
  job.params.dMax = static_cast<int>(dmax);
  job.params.aMin = parseNumber(o.amin, "--amin");
  if (job.params.aMin < 0) throw InputError("--amin: must be >= 0 mm^2, got " + o.amin);
  job.minFragment = parseNumber(o.minFragment, "--min-fragment");
  if (job.minFragment < 0) {
    throw InputError("--min-fragment: must be >= 0 mm^3, got " + o.minFragment);
  }
  if (o.path.empty() == o.at.empty()) {
    throw InputError("give exactly one of --path PATH.csv and --at X,Y,Z");
  }
  job.out = checkOutput(o.out, "--out", {".vtu"});
  if (!o.surface.empty()) job.surface = checkOutput(o.surface, "--surface", {".vtp", ".stl"});
  if (!o.stats.empty()) job.stats = checkOutput(o.stats, "--stats", {".json"});
  const std::vector<fs::path> outs{job.out, job.surface, job.stats};
  for (std::size_t i = 0; i < outs.size(); ++i)
    for (std::size_t j = i + 1; j < outs.size(); ++j)
      if (!outs[i].empty() && outs[i] == outs[j]) {
        throw InputError("output '" + outs[i].string() + "' is given twice");
      }

  job.structures = parseStructureInputs(o.structures);
  // The tool first (cheap), then the mesh.
  if (!o.at.empty()) {
    const core::Vec3 c = parsePoint(o.at);
    job.capsules.push_back({c, c, job.radius});
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(o.path, ec)) throw InputError("--path: '" + o.path + "' not found");
    const auto placements = core::readToolPathCsv(o.path);
    // Capsules erode exactly, so splitting only bounds the work per step; nothing is skipped.
    job.capsules = core::sweepCapsules(placements, job.radius, job.radius);
  }
  job.meshName = o.mesh;
  if (o.mesh == "cube12") {
    job.mesh = core::makeCube12(10.0);
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(o.mesh, ec)) {
      throw InputError("--mesh: '" + o.mesh + "' is neither cube12 nor an existing file");
    }
    const std::string ext = lowerExtension(o.mesh);
    if (ext != ".vtu" && ext != ".vtk") {
      throw InputError("--mesh: '" + o.mesh + "' must be cube12, a .vtu or a .vtk file");
    }
    job.mesh = io::readTetMesh(o.mesh);  // validated and oriented
  }
  return job;
}

/// Percentile by the nearest-rank method (p in 0..1) of sorted values.
double percentile(const std::vector<double>& sorted, double p) {
  if (sorted.empty()) return 0.0;
  const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(sorted.size())));
  return sorted[std::clamp<std::size_t>(rank, 1, sorted.size()) - 1];
}

/// A temporary name beside `final` keeping its extension (the writers pick the format by it).
fs::path temporaryFor(const fs::path& final) {
  fs::path t = final;
  t.replace_filename("." + final.stem().string() + ".tmp-" + std::to_string(::getpid()) +
                     final.extension().string());
  return t;
}

void runDrill(const DrillOptions& o) {
  DrillJob job = validate(o);
  std::cerr << "tetdrill drill: " << job.mesh.numTets() << " root tets, " << job.capsules.size()
            << " tool step(s), radius " << job.radius << " mm, dMax " << job.params.dMax << "\n";
  core::HierarchicalMesh hm(std::move(job.mesh), job.params);
  // Structures at risk: distance fields built once, each step measured before it erodes.
  std::optional<core::StructureMonitor> monitor;
  if (!job.structures.labelMap.empty()) {
    monitor.emplace(io::loadStructures(job.structures));
    std::cerr << "tetdrill drill: " << monitor->structures().size() << " structure(s) at risk\n";
  }

  std::vector<double> stepUs;
  stepUs.reserve(job.capsules.size());
  const std::size_t report = std::max<std::size_t>(1, job.capsules.size() / 10);
  for (std::size_t i = 0; i < job.capsules.size(); ++i) {
    if (monitor) monitor->observe(i, job.capsules[i]);
    const auto t0 = std::chrono::steady_clock::now();
    hm.erode(job.capsules[i]);
    const auto t1 = std::chrono::steady_clock::now();
    stepUs.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    if (job.capsules.size() > 20 && (i + 1) % report == 0) {
      std::cerr << "  step " << (i + 1) << "/" << job.capsules.size() << "\n";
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
  params["dmax"] = job.params.dMax;
  params["amin_mm2"] = job.params.aMin;
  params["min_fragment_mm3"] = job.minFragment;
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
  j["steps"] = stepUs.size();
  j["step_us"] = {{"median", percentile(sorted, 0.5)},
                  {"p99", percentile(sorted, 0.99)},
                  {"max", sorted.empty() ? 0.0 : sorted.back()}};
  j["fragments"] = {{"count", frags.volumesMm3.size()},
                    {"volumes_mm3", frags.volumesMm3},
                    {"deleted_volume_mm3", chips.removedVolumeMm3}};

  if (monitor) {
    const auto sj = structuresJson(*monitor);
    j["frame"] = sj["frame"];
    j["structures"] = sj["structures"];
    j["warning_events"] = sj["warning_events"];
  }

  // Write everything to temporaries, then rename: no half-written set of outputs on failure.
  std::vector<std::pair<fs::path, fs::path>> written;
  auto cleanup = [&written] {
    std::error_code ec;
    for (const auto& w : written) fs::remove(w.first, ec);
  };
  try {
    written.emplace_back(temporaryFor(job.out), job.out);
    io::writeSubTetsVtu(hm.remainingSubTets(), written.back().first);
    if (!job.surface.empty()) {
      written.emplace_back(temporaryFor(job.surface), job.surface);
      io::writeSurface(hm.visibleSurface(), written.back().first);
    }
    if (!job.stats.empty()) {
      written.emplace_back(temporaryFor(job.stats), job.stats);
      std::ofstream f(written.back().first, std::ios::binary | std::ios::trunc);
      f << j.dump(2) << "\n";
      f.close();
      if (!f) throw InputError("--stats: cannot write '" + job.stats.string() + "'");
    }
    for (const auto& w : written) fs::rename(w.first, w.second);
  } catch (const fs::filesystem_error& e) {
    cleanup();
    throw ProcessingError(std::string("cannot move output into place: ") + e.what());
  } catch (...) {
    cleanup();
    throw;
  }
  std::cerr << "tetdrill drill: removed " << (initial - remaining) << " of " << initial << " mm3; "
            << st.nodes << " nodes, " << st.visibleFaces << " visible faces, "
            << frags.volumesMm3.size() << " fragment(s); median step " << percentile(sorted, 0.5)
            << " us\n";
  if (monitor) printStructureSummary(*monitor, "drill");
  std::cerr << "tetdrill drill: wrote " << job.out.string()
            << (job.surface.empty() ? "" : ", " + job.surface.string())
            << (job.stats.empty() ? "" : ", " + job.stats.string()) << "\n";
}

}  // namespace

void addDrillCommand(CLI::App& app) {
  auto opts = std::make_shared<DrillOptions>();
  CLI::App* cmd = app.add_subcommand(
      "drill", "Erode a tet mesh with a spherical burr (sub-tetrahedral erosion, paper §3.2)");
  cmd->add_option("--mesh", opts->mesh, "cube12 (the paper's 12-tet cube, side 10 mm) or FILE.vtu")
      ->required();
  cmd->add_option("--path", opts->path, "Tool path CSV: header t,x,y,z[,radius] (s, mm)");
  cmd->add_option("--at", opts->at, "One placement X,Y,Z (mm)");
  cmd->add_option("--radius", opts->radius, "Burr radius (mm), > 0")->required();
  cmd->add_option("--dmax", opts->dmax, "Deepest refinement level, 0..20 (default 5)");
  cmd->add_option("--amin", opts->amin, "Do not refine faces below this area (mm^2; default 0)");
  cmd->add_option("-o,--out", opts->out, "Remaining sub-tets (.vtu)")->required();
  cmd->add_option("--surface", opts->surface, "Visible surface (.vtp or .stl)");
  cmd->add_option("--stats", opts->stats, "Statistics (.json)");
  cmd->add_option("--min-fragment", opts->minFragment,
                  "Delete loose fragments smaller than this (mm^3; default 0: keep all)");
  addStructureOptions(cmd, opts->structures);
  cmd->callback([opts] { runDrill(*opts); });
}

}  // namespace tetdrill::cli
