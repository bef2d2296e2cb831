// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/camera_presets.h"

#include <vtkCamera.h>
#include <vtkInformation.h>
#include <vtkInformationIntegerKey.h>
#include <vtkLight.h>
#include <vtkLightCollection.h>
#include <vtkNew.h>
#include <vtkRenderer.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>
#include <vector>

#include "tetdrill/core/error.h"

namespace tetdrill::render {

namespace {

/// VTK's default stereo eye angle, for the framing presets (whose distance depends on the size of
/// what they frame).
constexpr double kDefaultEyeAngleDeg = 2.0;
constexpr double kPi = 3.14159265358979323846;

core::Vec3 unitOr(const core::Vec3& v, const core::Vec3& fallback) {
  const double n = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(n > 1e-12) || !std::isfinite(n)) return fallback;
  return {v[0] / n, v[1] / n, v[2] / n};
}

/// Marks the microscope's headlight (the light kit has a headlight of its own).
vtkInformationIntegerKey* microscopeLightKey() {
  static vtkInformationIntegerKey* key =
      vtkInformationIntegerKey::MakeKey("TetDrillMicroscopeLight", "tetdrill::render");
  return key;
}

bool isMicroscopeLight(vtkLight* l) {
  return l->GetInformation() != nullptr && l->GetInformation()->Has(microscopeLightKey()) != 0;
}

}  // namespace

CameraPreset parseCameraPreset(std::string_view name, std::string_view option) {
  if (name == "iso") return CameraPreset::kIso;
  if (name == "front") return CameraPreset::kFront;
  if (name == "back") return CameraPreset::kBack;
  if (name == "left") return CameraPreset::kLeft;
  if (name == "right") return CameraPreset::kRight;
  if (name == "top") return CameraPreset::kTop;
  if (name == "bottom") return CameraPreset::kBottom;
  if (name == "microscope") return CameraPreset::kMicroscope;
  throw InputError(std::string(option) + ": unknown camera '" + std::string(name) + "' (expected " +
                   std::string(cameraPresetNames()) + ")");
}

std::string_view cameraPresetNames() { return "iso|front|back|left|right|top|bottom|microscope"; }

void applyCameraPreset(vtkRenderer* renderer, CameraPreset preset, std::array<double, 6> b) {
  if (b[1] <= b[0] && b[3] <= b[2] && b[5] <= b[4]) b = {-1, 1, -1, 1, -1, 1};
  if (preset == CameraPreset::kMicroscope) {
    MicroscopeView view;
    view.focus = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
    applyMicroscope(renderer, view);
    return;
  }
  setMicroscopeLight(renderer, false);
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
    case CameraPreset::kMicroscope:
      break;  // handled above
  }
  vtkCamera* cam = renderer->GetActiveCamera();
  const double c[3] = {0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])};
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + dir[0], c[1] + dir[1], c[2] + dir[2]);
  cam->SetViewUp(up[0], up[1], up[2]);
  cam->SetViewAngle(30.0);
  cam->SetEyeAngle(kDefaultEyeAngleDeg);
  renderer->ResetCamera(b.data());
  cam->Zoom(1.05);
  renderer->ResetCameraClippingRange();
}

double parseMicroscopeZoom(std::string_view text, std::string_view option) {
  std::string_view t = text;
  if (!t.empty() && (t.back() == 'x' || t.back() == 'X')) t.remove_suffix(1);
  double z = 0.0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), z);
  if (ec == std::errc() && end == t.data() + t.size() && !t.empty()) {
    for (const double step : kMicroscopeZooms)
      if (z == step) return z;
  }
  throw InputError(std::string(option) + ": '" + std::string(text) +
                   "' is not a microscope zoom step (expected 4, 6, 10 or 16)");
}

double microscopeFieldMm(double zoom) { return kMicroscopeFieldAt1xMm / zoom; }

double microscopeViewAngleDeg(double zoom) {
  return 2.0 * std::atan(0.5 * microscopeFieldMm(zoom) / kMicroscopeWorkingDistanceMm) * 180.0 /
         kPi;
}

double microscopeEyeAngleDeg() {
  return 2.0 * std::atan(0.5 * kMicroscopeStereoBaseMm / kMicroscopeWorkingDistanceMm) * 180.0 /
         kPi;
}

double nextMicroscopeZoom(double zoom, int steps) {
  // The step nearest to `zoom`, then `steps` along the list.
  int at = 0;
  for (int i = 1; i < static_cast<int>(kMicroscopeZooms.size()); ++i) {
    if (std::abs(kMicroscopeZooms[i] - zoom) < std::abs(kMicroscopeZooms[at] - zoom)) at = i;
  }
  at = std::clamp(at + steps, 0, static_cast<int>(kMicroscopeZooms.size()) - 1);
  return kMicroscopeZooms[at];
}

void applyMicroscope(vtkRenderer* renderer, const MicroscopeView& view) {
  if (!(view.zoom > 0.0) || !std::isfinite(view.zoom))
    throw InputError("zoom: " + std::to_string(view.zoom) + " is not a positive factor");
  const core::Vec3 dir = unitOr(view.directionOfProjection, {-1.0, 0.0, 0.0});
  core::Vec3 up = unitOr(view.viewUp, {0.0, 0.0, 1.0});
  // A view-up along the viewing direction leaves the roll undefined: take another axis.
  if (std::abs(dir[0] * up[0] + dir[1] * up[1] + dir[2] * up[2]) > 0.999)
    up = std::abs(dir[2]) < 0.9 ? core::Vec3{0.0, 0.0, 1.0} : core::Vec3{0.0, 1.0, 0.0};
  vtkCamera* cam = renderer->GetActiveCamera();
  const core::Vec3& f = view.focus;
  const double d = kMicroscopeWorkingDistanceMm;
  cam->SetFocalPoint(f[0], f[1], f[2]);
  cam->SetPosition(f[0] - d * dir[0], f[1] - d * dir[1], f[2] - d * dir[2]);
  cam->SetViewUp(up[0], up[1], up[2]);
  cam->OrthogonalizeViewUp();
  cam->SetViewAngle(microscopeViewAngleDeg(view.zoom));
  cam->SetEyeAngle(microscopeEyeAngleDeg());
  setMicroscopeLight(renderer, true);
  renderer->ResetCameraClippingRange();
}

void fitClippingRange(vtkRenderer* renderer) { renderer->ResetCameraClippingRange(); }

void setMicroscopeLight(vtkRenderer* renderer, bool on) {
  vtkLightCollection* lights = renderer->GetLights();
  std::vector<vtkLight*> all;
  lights->InitTraversal();
  while (vtkLight* l = lights->GetNextItem()) all.push_back(l);
  bool haveHeadlight = false;
  for (vtkLight* l : all) {
    if (isMicroscopeLight(l)) {
      if (on) {
        haveHeadlight = true;
        l->SwitchOn();
      } else {
        renderer->RemoveLight(l);
      }
    } else {
      l->SetSwitch(on ? 0 : 1);
    }
  }
  if (on && !haveHeadlight) {
    vtkNew<vtkLight> head;
    head->SetLightTypeToHeadlight();
    head->SetIntensity(1.0);
    if (head->GetInformation() == nullptr) {
      vtkNew<vtkInformation> info;
      head->SetInformation(info);
    }
    head->GetInformation()->Set(microscopeLightKey(), 1);
    renderer->AddLight(head);
  }
}

bool microscopeLightOn(vtkRenderer* renderer) {
  vtkLightCollection* lights = renderer->GetLights();
  lights->InitTraversal();
  while (vtkLight* l = lights->GetNextItem()) {
    if (isMicroscopeLight(l) && l->GetSwitch() != 0) return true;
  }
  return false;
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
