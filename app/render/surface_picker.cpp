// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/surface_picker.h"

#include <vtkCamera.h>
#include <vtkCellPicker.h>
#include <vtkProp.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cmath>

#include "tetdrill/render/bone_scene.h"

namespace tetdrill::render {

SurfacePicker::SurfacePicker(const BoneScene& scene)
    : scene_(scene), picker_(vtkCellPicker::New()) {
  picker_->SetTolerance(0.0005);
  picker_->PickFromListOn();
}

SurfacePicker::~SurfacePicker() { picker_->Delete(); }

void SurfacePicker::refresh() {
  picker_->InitializePickList();
  const std::vector<vtkProp*> props = scene_.surfaceProps();
  for (vtkProp* p : props) picker_->AddPickList(p);
  pickCount_ = props.size();
}

void SurfacePicker::clear() { picker_->InitializePickList(); }

bool SurfacePicker::stale() const { return scene_.surfaceProps().size() != pickCount_; }

namespace {

/// The world point at display (x, y) and depth z (0 near plane, 1 far plane).
void displayToWorld(vtkRenderer* ren, double x, double y, double z, double world[3]) {
  ren->SetDisplayPoint(x, y, z);
  ren->DisplayToWorld();
  double w[4];
  ren->GetWorldPoint(w);
  const double h = w[3] != 0.0 ? w[3] : 1.0;
  for (int k = 0; k < 3; ++k) world[k] = w[k] / h;
}

}  // namespace

bool SurfacePicker::pick(double x, double y, core::Vec3& point, core::Vec3& normal) {
  vtkRenderer* ren = scene_.renderer();
  vtkRenderWindow* window = ren->GetRenderWindow();
  int hit = 0;
  if (window != nullptr && window->GetStereoRender() != 0 &&
      window->GetStereoType() == VTK_STEREO_SPLITVIEWPORT_HORIZONTAL) {
    // Side by side: VTK renders each eye over the whole viewport and squeezes it into its half
    // (stereo.h), so a cursor in a half is the point at twice its distance from the half's left
    // edge in that eye's picture. The ray runs from that eye's near plane to its far plane
    // through the eye's own (sheared) projection, not from the camera's centre.
    const int* size = window->GetSize();
    const double* vp = ren->GetViewport();
    const double x0 = vp[0] * size[0];
    const double mid = x0 + 0.5 * (vp[2] - vp[0]) * size[0];
    const bool leftEye = x < mid;
    const double eyeX = x0 + 2.0 * (x - (leftEye ? x0 : mid));
    vtkCamera* cam = ren->GetActiveCamera();
    const int wasLeft = cam->GetLeftEye();
    cam->SetLeftEye(leftEye ? 1 : 0);
    double nearPoint[3], farPoint[3];
    displayToWorld(ren, eyeX, y, 0.0, nearPoint);
    displayToWorld(ren, eyeX, y, 1.0, farPoint);
    cam->SetLeftEye(wasLeft);
    hit = picker_->Pick3DPoint(nearPoint, farPoint, ren);
  } else {
    hit = picker_->Pick(x, y, 0.0, ren);
  }
  if (hit == 0) return false;
  double p[3], n[3];
  picker_->GetPickPosition(p);
  picker_->GetPickNormal(n);
  point = {p[0], p[1], p[2]};
  normal = {n[0], n[1], n[2]};
  const double l = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
  if (l > 1e-12)
    for (double& v : normal) v /= l;
  const core::Vec3 cam = scene_.cameraFrame().position;
  const double towards = normal[0] * (cam[0] - point[0]) + normal[1] * (cam[1] - point[1]) +
                         normal[2] * (cam[2] - point[2]);
  if (towards < 0.0)
    for (double& v : normal) v = -v;
  return true;
}

}  // namespace tetdrill::render
