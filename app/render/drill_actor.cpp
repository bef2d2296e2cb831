// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/drill_actor.h"

#include <vtkActor.h>
#include <vtkCylinderSource.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>
#include <vtkTransform.h>

#include <algorithm>
#include <cmath>

namespace tetdrill::render {

namespace {

/// Colours of the steel burr (gold while it spins) and of the handpiece.
constexpr double kSteelColor[3] = {0.78, 0.79, 0.83};
constexpr double kSpinColor[3] = {0.93, 0.80, 0.45};
constexpr double kHandleColor[3] = {0.30, 0.33, 0.38};

}  // namespace

struct DrillActor::Parts {
  vtkNew<vtkSphereSource> burrSource;
  vtkNew<vtkCylinderSource> shaftSource;
  vtkNew<vtkCylinderSource> handleSource;
  vtkNew<vtkActor> burr;
  vtkNew<vtkActor> shaft;
  vtkNew<vtkActor> handle;
  vtkNew<vtkTransform> drillTransform;
  vtkNew<vtkTransform> burrTransform;
  double radius = -1.0;
  bool shown = false;
};

DrillActor::DrillActor(vtkRenderer* renderer) : parts_(std::make_unique<Parts>()) {
  Parts& d = *parts_;
  d.burrSource->SetThetaResolution(24);
  d.burrSource->SetPhiResolution(16);
  d.shaftSource->SetResolution(24);
  d.handleSource->SetResolution(32);
  vtkActor* parts[3] = {d.burr, d.shaft, d.handle};
  vtkAlgorithm* sources[3] = {d.burrSource, d.shaftSource, d.handleSource};
  for (int i = 0; i < 3; ++i) {
    vtkNew<vtkPolyDataMapper> m;
    m->SetInputConnection(sources[i]->GetOutputPort());
    parts[i]->SetMapper(m);
    parts[i]->PickableOff();
    parts[i]->VisibilityOff();
    parts[i]->GetProperty()->SetSpecular(0.7);
    parts[i]->GetProperty()->SetSpecularPower(50.0);
    parts[i]->GetProperty()->SetInterpolationToPhong();
    renderer->AddActor(parts[i]);
  }
  d.burr->GetProperty()->SetColor(kSteelColor[0], kSteelColor[1], kSteelColor[2]);
  d.shaft->GetProperty()->SetColor(kSteelColor[0], kSteelColor[1], kSteelColor[2]);
  d.handle->GetProperty()->SetColor(kHandleColor[0], kHandleColor[1], kHandleColor[2]);
  d.handle->GetProperty()->SetSpecular(0.3);
  // Pre-multiplied: the spin about the burr's own axis comes before the drill's placement.
  d.burrTransform->SetInput(d.drillTransform);
  d.shaft->SetUserTransform(d.drillTransform);
  d.handle->SetUserTransform(d.drillTransform);
  d.burr->SetUserTransform(d.burrTransform);
}

DrillActor::~DrillActor() = default;

void DrillActor::setPose(const DrillPose& pose) {
  Parts& d = *parts_;
  const double r = std::max(pose.burrRadius, 1e-3);
  if (r != d.radius) {
    d.radius = r;
    d.burrSource->SetRadius(r);
    const double shaftLength = std::max(12.0 * r, 15.0);
    d.shaftSource->SetRadius(0.35 * r);
    d.shaftSource->SetHeight(shaftLength);
    d.shaftSource->SetCenter(0.0, 0.5 * shaftLength, 0.0);
    const double handleLength = std::max(30.0 * r, 40.0);
    d.handleSource->SetRadius(std::max(1.6 * r, 3.0));
    d.handleSource->SetHeight(handleLength);
    d.handleSource->SetCenter(0.0, shaftLength + 0.5 * handleLength, 0.0);
  }
  // Rotation taking +y onto the axis: about y x axis by the angle between them.
  core::Vec3 a = pose.axis;
  const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  if (len > 1e-12) {
    for (double& v : a) v /= len;
  } else {
    a = {0.0, 1.0, 0.0};
  }
  const double angle = std::acos(std::clamp(a[1], -1.0, 1.0)) * 180.0 / M_PI;
  double rx = a[2], rz = -a[0];  // (0,1,0) x a
  if (std::hypot(rx, rz) < 1e-9) {
    rx = 1.0;
    rz = 0.0;
  }
  d.drillTransform->Identity();
  d.drillTransform->PostMultiply();
  d.drillTransform->RotateWXYZ(angle, rx, 0.0, rz);
  d.drillTransform->Translate(pose.center[0], pose.center[1], pose.center[2]);
  d.burrTransform->Identity();
  d.burrTransform->RotateY(pose.spinAngleDeg);
  const double* col = pose.spinning ? kSpinColor : kSteelColor;
  d.burr->GetProperty()->SetColor(col[0], col[1], col[2]);
  setVisible(true);
}

void DrillActor::setVisible(bool visible) {
  parts_->shown = visible;
  parts_->burr->SetVisibility(visible);
  parts_->shaft->SetVisibility(visible);
  parts_->handle->SetVisibility(visible);
}

bool DrillActor::visible() const { return parts_->shown; }

}  // namespace tetdrill::render
