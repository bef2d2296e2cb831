// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/stereo.h"

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::render {

StereoMode parseStereoMode(std::string_view name, std::string_view option) {
  if (name == "off") return StereoMode::kOff;
  if (name == "anaglyph") return StereoMode::kAnaglyph;
  if (name == "side-by-side") return StereoMode::kSideBySide;
  if (name == "crystal-eyes") return StereoMode::kCrystalEyes;
  throw InputError(std::string(option) + ": unknown stereo mode '" + std::string(name) +
                   "' (expected " + std::string(stereoModeNames()) + ")");
}

std::string_view stereoModeNames() { return "off|anaglyph|side-by-side|crystal-eyes"; }

const char* stereoModeName(StereoMode mode) {
  switch (mode) {
    case StereoMode::kOff:
      return "off";
    case StereoMode::kAnaglyph:
      return "anaglyph";
    case StereoMode::kSideBySide:
      return "side-by-side";
    case StereoMode::kCrystalEyes:
      return "crystal-eyes";
  }
  return "?";
}

int vtkStereoType(StereoMode mode) {
  switch (mode) {
    case StereoMode::kOff:
      return 0;
    case StereoMode::kAnaglyph:
      return VTK_STEREO_ANAGLYPH;
    case StereoMode::kSideBySide:
      return VTK_STEREO_SPLITVIEWPORT_HORIZONTAL;
    case StereoMode::kCrystalEyes:
      return VTK_STEREO_CRYSTAL_EYES;
  }
  return 0;
}

namespace {

/// Before every frame of a window in side-by-side stereo: each renderer's camera takes the aspect
/// ratio of half its viewport. VTK 9.1 renders each eye into half the viewport but projects with
/// the whole viewport's aspect, which squeezes both pictures to half their width (the "half
/// side-by-side" of 3D TVs); a stereo viewer, or free viewing, needs undistorted halves.
void halfViewportAspect(vtkObject* caller, unsigned long /*event*/, void* /*client*/,
                        void* /*call*/) {
  auto* window = static_cast<vtkRenderWindow*>(caller);
  const bool sideBySide = window->GetStereoRender() != 0 &&
                          window->GetStereoType() == VTK_STEREO_SPLITVIEWPORT_HORIZONTAL;
  const int* size = window->GetSize();
  vtkRendererCollection* renderers = window->GetRenderers();
  renderers->InitTraversal();
  while (vtkRenderer* r = renderers->GetNextItem()) {
    vtkCamera* cam = r->GetActiveCamera();
    if (!sideBySide) {
      cam->UseExplicitAspectRatioOff();
      continue;
    }
    const double* vp = r->GetViewport();
    const double w = 0.5 * (vp[2] - vp[0]) * size[0];
    const double h = (vp[3] - vp[1]) * size[1];
    if (w > 0.0 && h > 0.0) {
      cam->SetExplicitAspectRatio(w / h);
      cam->UseExplicitAspectRatioOn();
    }
  }
}

vtkCallbackCommand* halfViewportAspectCommand() {
  // Never freed: windows may outlive any static destructor order.
  static vtkCallbackCommand* command = [] {
    vtkCallbackCommand* c = vtkCallbackCommand::New();
    c->SetCallback(halfViewportAspect);
    return c;
  }();
  return command;
}

}  // namespace

void applyStereo(vtkRenderWindow* window, StereoMode mode) {
  vtkCallbackCommand* aspect = halfViewportAspectCommand();
  if (window->HasObserver(vtkCommand::StartEvent, aspect) == 0)
    window->AddObserver(vtkCommand::StartEvent, aspect);
  if (mode == StereoMode::kOff) {
    window->SetStereoRender(0);
    return;
  }
  if (mode == StereoMode::kCrystalEyes && window->GetStereoCapableWindow() == 0) {
    // Quad-buffered stereo needs a context made with a stereo visual: drop the current one,
    // the next Render() makes it again (the window itself, when not VTK's, stays).
    window->Finalize();
    window->SetStereoCapableWindow(1);
  }
  window->SetStereoType(vtkStereoType(mode));
  if (mode == StereoMode::kAnaglyph) {
    // VTK's defaults, stated: red from the left eye, green and blue (cyan) from the right, 65 %
    // of the colour kept (fully saturated colours rival between the eyes).
    window->SetAnaglyphColorMask(4, 3);
    window->SetAnaglyphColorSaturation(0.65F);
  }
  window->SetStereoRender(1);
}

}  // namespace tetdrill::render
