// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill render INPUT --out SHOT.png`: the drilled bone rendered offscreen, with no X server
// (EGL on Mesa's surfaceless platform) or on an X display (`--backend`, offscreen.h).
#include <array>
#include <cmath>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "cli_support.h"
#include "commands.h"
#include "render_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/session.h"
#include "tetdrill/render/stereo.h"

namespace tetdrill::cli {

namespace {

struct RenderOptions {
  std::string input;
  std::string camera = "iso";
  std::string size = "1024x768";
  std::string backend = "auto";
  std::string out;
  bool exactFaces = false;
  std::string zoom;  ///< microscope zoom step; empty: the default (camera_presets.h)
  std::string stereo = "off";
  std::string trajectory;  ///< a device script (t,x,y,z[,dx,dy,dz | ,qw,qx,qy,qz]): draw the drill
  double atS = -1.0;       ///< time in the trajectory (< 0: its last sample)
  double burrRadius = 1.5;
};

/// The drill where a device script has it at time t (< 0: the end), as the simulator's scripted
/// device would report it (linear interpolation, axis normalised).
render::DrillPose trajectoryPose(const RenderOptions& o) {
  if (!(o.burrRadius > 0.0 && o.burrRadius <= 10.0)) {
    throw InputError("--burr-radius: must be in (0, 10] mm");
  }
  haptics::ScriptedDevice script(o.trajectory);  // InputError "FILE:LINE: problem"
  haptics::DeviceSample s;
  script.poll(o.atS < 0.0 ? script.duration() : o.atS, s);
  render::DrillPose pose;
  pose.center = s.position;
  const double n = std::sqrt(s.axis[0] * s.axis[0] + s.axis[1] * s.axis[1] + s.axis[2] * s.axis[2]);
  pose.axis = n > 1e-12 ? core::Vec3{s.axis[0] / n, s.axis[1] / n, s.axis[2] / n}
                        : core::Vec3{0.0, 0.0, 1.0};
  pose.burrRadius = o.burrRadius;
  pose.spinning = (s.buttons & haptics::kButtonSpin) != 0;
  return pose;
}

void runRender(const RenderOptions& o) {
  const render::CameraPreset preset = render::parseCameraPreset(o.camera, "--camera");
  const render::RenderBackend backend = parseBackend(o.backend);
  const render::StereoMode stereo = render::parseStereoMode(o.stereo, "--stereo");
  if (stereo == render::StereoMode::kCrystalEyes)
    throw InputError(
        "--stereo: crystal-eyes needs a stereo display (tetdrill-gui, View > Stereo); "
        "pictures take anaglyph or side-by-side");
  const double zoom = o.zoom.empty() ? render::kMicroscopeDefaultZoom
                                     : render::parseMicroscopeZoom(o.zoom, "--zoom");
  if (!o.zoom.empty() && preset != render::CameraPreset::kMicroscope)
    throw InputError("--zoom: only with --camera microscope");
  int w = 0;
  int h = 0;
  parseSize(o.size, w, h);
  std::optional<render::DrillPose> drill;
  if (!o.trajectory.empty()) drill = trajectoryPose(o);  // bad scripts fail before any work
  render::SceneInput in = render::loadSceneInput(o.input);
  render::BoneScene scene;
  scene.setSmoothCuts(!o.exactFaces);
  if (in.mesh) {
    for (const core::Capsule& c : in.erodedCapsules) scene.addErodedCapsule(c);
    scene.setMesh(*in.mesh);
  } else {
    scene.setStaticSurface(in.surface);
  }
  if (scene.triangleCount() == 0) throw InputError(o.input + ": nothing visible to render");
  if (drill) scene.setDrill(*drill);
  scene.applyCamera(preset);
  if (preset == render::CameraPreset::kMicroscope) {
    // Focused where the drill last cut (a session's last capsule), else on the centre.
    render::MicroscopeView view;
    view.zoom = zoom;
    const std::array<double, 6> b = scene.bounds();
    view.focus = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
    if (!in.erodedCapsules.empty()) view.focus = in.erodedCapsules.back().b;
    render::applyMicroscope(scene.renderer(), view);
  }
  render::RenderBackend used = backend;
  render::writePng(render::renderOffscreen(scene, w, h, stereo, backend, &used), o.out);
  std::cout << "wrote " << o.out << " (" << w << "x" << h << ", " << scene.triangleCount()
            << " triangles, " << render::renderBackendName(used);
  if (preset == render::CameraPreset::kMicroscope)
    std::cout << ", microscope " << zoom << "x, field " << std::setprecision(3)
              << render::microscopeFieldMm(zoom) << " mm";
  if (stereo != render::StereoMode::kOff)
    std::cout << ", stereo " << render::stereoModeName(stereo);
  std::cout << ")\n";
}

}  // namespace

void addRenderCommand(CLI::App& app) {
  auto opts = std::make_shared<RenderOptions>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Render a mesh, surface or session offscreen to a PNG (no X server needed)");
  cmd->add_option("input", opts->input, "INPUT.vtu | INPUT.vtk | INPUT.vtp | SESSION | cube12")
      ->required();
  cmd->add_option("--camera", opts->camera,
                  "View: " + std::string(render::cameraPresetNames()) + " (default iso)");
  cmd->add_option("--zoom", opts->zoom,
                  "Microscope zoom step with --camera microscope: 4, 6, 10 or 16 (default 10; "
                  "working distance 250 mm, field 200 mm / zoom)");
  cmd->add_option("--stereo", opts->stereo,
                  "Stereo: off|anaglyph|side-by-side (default off; red-cyan glasses for "
                  "anaglyph, left eye in the left half for side-by-side)");
  cmd->add_option("--size", opts->size, "Image size WIDTHxHEIGHT (default 1024x768)");
  cmd->add_option("--backend", opts->backend,
                  "OpenGL context: " + render::renderBackendNames() +
                      " (default auto: EGL without a display server when it initialises, else "
                      "X11 on DISPLAY)");
  cmd->add_option("--out", opts->out, "PNG file to write")->required();
  cmd->add_flag("--exact-faces", opts->exactFaces,
                "Show the exact sub-tet faces of cuts (default: the true, smooth cut surface)");
  cmd->add_option("--trajectory", opts->trajectory,
                  "Draw the drill where this device script (tetdrill simulate --device "
                  "scripted:CSV; shaft from dx,dy,dz or qw,qx,qy,qz) has it");
  cmd->add_option("--at", opts->atS, "Time in the trajectory, s (default: its last sample)");
  cmd->add_option("--burr-radius", opts->burrRadius,
                  "Burr radius of the drawn drill, mm (default 1.5)");
  // Library errors name parameters ("image size"); withCliWording says them as this program's
  // flags.
  cmd->callback([opts] { withCliWording([&] { runRender(*opts); }); });
}

}  // namespace tetdrill::cli
