// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill compare A.vtu B.vtu --original BONE.vtu`: a trainee's cavity against an expert's
// (io/cavity_compare.h): Dice, 95 % Hausdorff, volume difference, and a picture of cavity A's
// surface coloured by its distance to cavity B's, with a colour bar in mm. Outputs are staged
// and renamed together after everything was computed and rendered.
#include <vtkActor.h>
#include <vtkLookupTable.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>

#include <algorithm>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_support.h"
#include "commands.h"
#include "render_cli.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/cavity_compare.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill::cli {

namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::string a;
  std::string b;
  std::string original;
  std::string voxel = "0";
  std::string stats;
  std::string png;
  std::string size = "1024x768";
  std::string camera = "iso";
  std::string backend = "auto";
};

// Cavity A's surface coloured by "distance_mm" (blue 0 .. red at `top`), B's as a faint ghost.
render::RgbImage picture(const io::CavityComparison& c, const CompareOptions& o, double top) {
  int w = 0, h = 0;
  parseSize(o.size, w, h);
  const render::CameraPreset preset = render::parseCameraPreset(o.camera, "--camera");
  const render::RenderBackend backend = parseBackend(o.backend);
  render::BoneScene scene;
  scene.setDrillVisible(false);
  vtkRenderer* ren = scene.renderer();
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  lut->SetHueRange(0.667, 0.0);  // blue (on B's surface) to red (far from it)
  lut->SetTableRange(0.0, top);
  lut->SetNumberOfTableValues(256);
  lut->Build();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(c.surfaceA);
  mapper->SetLookupTable(lut);
  mapper->SetScalarModeToUsePointFieldData();
  mapper->SelectColorArray("distance_mm");
  mapper->SetScalarRange(0.0, top);
  mapper->ScalarVisibilityOn();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  ren->AddActor(actor);
  auto ghostMapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  ghostMapper->SetInputData(c.surfaceB);
  ghostMapper->ScalarVisibilityOff();
  auto ghost = vtkSmartPointer<vtkActor>::New();
  ghost->SetMapper(ghostMapper);
  ghost->GetProperty()->SetColor(0.85, 0.85, 0.85);
  ghost->GetProperty()->SetOpacity(0.25);
  ren->AddActor(ghost);
  // Depth peeling for the translucent ghost: VTK's default order-independent translucency pass
  // raises GL_INVALID_OPERATION in Mesa's surfaceless EGL context.
  ren->UseDepthPeelingOn();
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle("distance to B (mm)");
  bar->SetNumberOfLabels(5);
  bar->SetLabelFormat("%.2f");
  bar->SetPosition(0.8, 0.12);
  bar->SetWidth(0.16);
  bar->SetHeight(0.78);
  bar->UnconstrainedFontSizeOn();
  bar->GetTitleTextProperty()->SetFontSize(std::max(14, h / 40));
  bar->GetLabelTextProperty()->SetFontSize(std::max(12, h / 48));
  bar->GetTitleTextProperty()->SetColor(1, 1, 1);
  bar->GetLabelTextProperty()->SetColor(1, 1, 1);
  ren->AddViewProp(bar);
  auto caption = vtkSmartPointer<vtkTextActor>::New();
  std::ostringstream text;
  text << std::fixed << std::setprecision(3) << "A: " << fs::path(o.a).filename().string()
       << " coloured by the distance to B: " << fs::path(o.b).filename().string() << " (grey)\n"
       << "Dice " << c.dice << "   HD95 " << c.hausdorff95Mm << " mm   volume B - A "
       << std::setprecision(2) << c.volumeDifferenceMm3 << " mm3 (" << std::setprecision(1)
       << c.volumeDifferencePercent << " %)";
  caption->SetInput(text.str().c_str());
  caption->GetTextProperty()->SetFontSize(std::max(12, h / 48));
  caption->GetTextProperty()->SetColor(1, 1, 1);
  caption->SetPosition(12, 12);
  ren->AddViewProp(caption);
  double b[6];
  c.surfaceA->GetBounds(b);
  render::applyCameraPreset(ren, preset, {b[0], b[1], b[2], b[3], b[4], b[5]});
  return render::renderOffscreen(scene, w, h, backend);
}

void runCompare(const CompareOptions& o) {
  fs::path stats, png;
  if (!o.stats.empty()) stats = checkOutput(o.stats, "--stats", {".json"});
  if (!o.png.empty()) png = checkOutput(o.png, "--png", {".png"});
  requireDistinct({stats, png});
  io::CavityCompareParams params;
  params.voxelMm = parseNumber(o.voxel, "--voxel");
  if (params.voxelMm < 0) throw InputError("--voxel: must be >= 0 mm, got " + o.voxel);
  core::TetMesh original;
  if (o.original == "cube12") {
    original = core::makeCube12(10.0);
    core::validateAndOrient(original, "cube12");
  } else {
    std::error_code ec;
    if (!fs::is_regular_file(o.original, ec)) {
      throw InputError("--original: '" + o.original + "' is neither cube12 nor an existing file");
    }
    original = io::readTetMesh(o.original);
  }
  const io::CavityComparison c = io::compareCavities(original, o.original, o.a, o.b, params);

  nlohmann::ordered_json j;
  j["units"] = {{"length", "mm"}, {"volume", "mm3"}};
  j["a"] = o.a;
  j["b"] = o.b;
  j["original"] = o.original;
  j["volume_a_mm3"] = c.volumeAMm3;
  j["volume_b_mm3"] = c.volumeBMm3;
  j["volume_difference_mm3"] = c.volumeDifferenceMm3;
  j["volume_difference_percent"] = c.volumeDifferencePercent;
  j["dice"] = c.dice;
  j["hausdorff95_mm"] = c.hausdorff95Mm;
  j["hausdorff_max_mm"] = c.hausdorffMaxMm;
  j["mean_surface_distance_mm"] = c.meanSurfaceDistanceMm;
  j["voxel_mm"] = c.voxelMm;
  j["grid"] = c.gridSize;
  j["voxels"] = {{"a", c.voxelsA}, {"b", c.voxelsB}, {"both", c.voxelsBoth}};

  StagedOutputs staged;
  if (!png.empty()) {
    // The colour scale ends at the 95 % Hausdorff distance (at least one voxel): outliers
    // saturate instead of washing out the rest.
    const double top = std::max(c.hausdorff95Mm, c.voxelMm);
    j["picture"] = {{"file", o.png}, {"colour_range_mm", {0.0, top}}};
    render::writePng(picture(c, o, top), staged.stage(png));
  }
  if (!stats.empty()) staged.writeText(stats, j.dump(2) + "\n");
  staged.commit();
  std::ostringstream s;
  s << std::fixed << std::setprecision(3) << "compare: Dice " << c.dice << ", HD95 "
    << c.hausdorff95Mm << " mm, volume A " << c.volumeAMm3 << " mm3, B " << c.volumeBMm3
    << " mm3, difference " << c.volumeDifferenceMm3 << " mm3 (" << std::setprecision(1)
    << c.volumeDifferencePercent << " %); voxel " << std::setprecision(3) << c.voxelMm << " mm";
  std::cout << s.str() << "\n";
}

}  // namespace

void addCompareCommand(CLI::App& app) {
  auto opts = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "Compare two drilled cavities of one bone (Dice, 95 % Hausdorff, volumes)");
  cmd->add_option("a", opts->a, "Drilled VTU A (tetdrill drill -o), e.g. the trainee's")
      ->required();
  cmd->add_option("b", opts->b, "Drilled VTU B of the same bone, e.g. the expert's")->required();
  cmd->add_option("--original", opts->original, "The undrilled root mesh (.vtu/.vtk or cube12)")
      ->required();
  cmd->add_option("--voxel", opts->voxel, "Voxel edge of the overlap grid, mm (default auto)");
  cmd->add_option("--stats", opts->stats, "Results (.json)");
  cmd->add_option("--png", opts->png, "Picture of A's cavity coloured by the distance to B's");
  cmd->add_option("--size", opts->size, "Picture size WIDTHxHEIGHT (default 1024x768)");
  cmd->add_option("--camera", opts->camera,
                  "View: " + std::string(render::cameraPresetNames()) + " (default iso)");
  cmd->add_option("--backend", opts->backend,
                  "OpenGL context: " + render::renderBackendNames() + " (default auto)");
  cmd->callback([opts] { withCliWording([&] { runCompare(*opts); }); });
}

}  // namespace tetdrill::cli
