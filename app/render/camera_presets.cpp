// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/camera_presets.h"

#include <vtkCamera.h>
#include <vtkRenderer.h>

#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::render {

CameraPreset parseCameraPreset(std::string_view name, std::string_view option) {
  if (name == "iso") return CameraPreset::kIso;
  if (name == "front") return CameraPreset::kFront;
  if (name == "back") return CameraPreset::kBack;
  if (name == "left") return CameraPreset::kLeft;
  if (name == "right") return CameraPreset::kRight;
  if (name == "top") return CameraPreset::kTop;
  if (name == "bottom") return CameraPreset::kBottom;
  throw InputError(std::string(option) + ": unknown camera '" + std::string(name) + "' (expected " +
                   std::string(cameraPresetNames()) + ")");
}

std::string_view cameraPresetNames() { return "iso|front|back|left|right|top|bottom"; }

void applyCameraPreset(vtkRenderer* renderer, CameraPreset preset, std::array<double, 6> b) {
  core::Vec3 dir{1, -1, 1};
  core::Vec3 up{0, 0, 1};
  switch (preset) {
    case CameraPreset::kIso:
      dir = {1, -1, 0.8};
      break;
    case CameraPreset::kFront:
      dir = {0, -1, 0};
      break;
    case CameraPreset::kBack:
      dir = {0, 1, 0};
      break;
    case CameraPreset::kLeft:
      dir = {1, 0, 0};
      break;
    case CameraPreset::kRight:
      dir = {-1, 0, 0};
      break;
    case CameraPreset::kTop:
      dir = {0, 0, 1};
      up = {0, -1, 0};
      break;
    case CameraPreset::kBottom:
      dir = {0, 0, -1};
      up = {0, -1, 0};
      break;
  }
  if (b[1] <= b[0] && b[3] <= b[2] && b[5] <= b[4]) b = {-1, 1, -1, 1, -1, 1};
  vtkCamera* cam = renderer->GetActiveCamera();
  const double c[3] = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + dir[0], c[1] + dir[1], c[2] + dir[2]);
  cam->SetViewUp(up[0], up[1], up[2]);
  cam->SetViewAngle(30.0);
  renderer->ResetCamera(b.data());
  cam->Zoom(1.05);
  renderer->ResetCameraClippingRange();
}

CameraFrame cameraFrame(vtkRenderer* renderer) {
  vtkCamera* cam = renderer->GetActiveCamera();
  CameraFrame f;
  cam->GetPosition(f.position.data());
  cam->GetViewUp(f.viewUp.data());
  cam->GetDirectionOfProjection(f.directionOfProjection.data());
  return f;
}

}  // namespace tetdrill::render
