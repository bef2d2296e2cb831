// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/stereo.h"

#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCommand.h>
#include <vtkMatrix4x4.h>
#include <vtkNew.h>
#include <vtkPerspectiveTransform.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkRendererCollection.h>

#include <cmath>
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
/// ratio of half its viewport. VTK 9.1 draws each eye over the whole viewport, projected with the
/// whole viewport's aspect, and keeps every other column of it (sideBySideRay), which squeezes
/// both pictures to half their width (the "half side-by-side" of 3D TVs); a stereo viewer, or
/// free viewing, needs undistorted halves.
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

void eyeWorldToClip(vtkRenderer* renderer, bool leftEye, double aspect, double matrix[16]) {
  vtkCamera* cam = renderer->GetActiveCamera();
  // VTK's projection of an eye is frustum × shear (vtkCamera::ComputeProjectionTransform, the
  // shear applied first, in view coordinates). The composite matrix is the same without the
  // shear whatever the camera's stereo state, so: composite × inverse(view) × shear ×
  // model-view.
  vtkNew<vtkMatrix4x4> centre;
  centre->DeepCopy(cam->GetCompositeProjectionTransformMatrix(aspect, -1.0, 1.0));
  vtkNew<vtkMatrix4x4> viewInverse;
  vtkMatrix4x4::Invert(cam->GetViewTransformMatrix(), viewInverse);
  vtkNew<vtkPerspectiveTransform> shear;
  shear->Stereo((leftEye ? -0.5 : 0.5) * cam->GetEyeAngle(), cam->GetDistance());
  vtkNew<vtkMatrix4x4> m;
  vtkMatrix4x4::Multiply4x4(centre, viewInverse, m);
  vtkMatrix4x4::Multiply4x4(m, shear->GetMatrix(), m);
  vtkMatrix4x4::Multiply4x4(m, cam->GetModelViewTransformMatrix(), m);
  for (int i = 0; i < 16; ++i) matrix[i] = m->GetElement(i / 4, i % 4);
}

bool sideBySideRay(vtkRenderer* renderer, double x, double y, double nearPoint[3],
                   double farPoint[3], bool* leftEye) {
  vtkRenderWindow* window = renderer->GetRenderWindow();
  if (window == nullptr) return false;
  // vtkStereoCompositor::SplitViewportHorizontal over the whole window: the left half's column i
  // is the left eye's column 2i, the right half's column ceil(W/2) + i the right eye's column
  // 2i. Pixel centres (i + 0.5) go to pixel centres (2i + 0.5).
  const int width = window->GetSize()[0];
  const double rightStart = std::ceil(0.5 * width);
  const bool left = x < rightStart;
  if (leftEye != nullptr) *leftEye = left;
  const double eyeX = 2.0 * (left ? x : x - rightStart) - 0.5;
  // The renderer's viewport in pixels, as the eye is drawn into it (vtkOpenGLCamera::Render).
  int usize = 0, vsize = 0, llx = 0, lly = 0;
  renderer->GetTiledSizeAndOrigin(&usize, &vsize, &llx, &lly);
  if (usize <= 0 || vsize <= 0) return false;
  const double vx = 2.0 * (eyeX - llx) / usize - 1.0;
  const double vy = 2.0 * (y - lly) / vsize - 1.0;
  double m[16], inverse[16];
  eyeWorldToClip(renderer, left, renderer->GetTiledAspectRatio(), m);
  vtkMatrix4x4::Invert(m, inverse);
  for (int end = 0; end < 2; ++end) {
    const double clip[4] = {vx, vy, end == 0 ? -1.0 : 1.0, 1.0};
    double world[4];
    vtkMatrix4x4::MultiplyPoint(inverse, clip, world);
    double* out = end == 0 ? nearPoint : farPoint;
    for (int k = 0; k < 3; ++k) out[k] = world[k] / world[3];
  }
  return true;
}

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
