// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/surface_picker.h"

#include <vtkCellPicker.h>
#include <vtkProp.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>

#include <cmath>

#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/stereo.h"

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

bool SurfacePicker::pick(double x, double y, core::Vec3& point, core::Vec3& normal) {
  vtkRenderer* ren = scene_.renderer();
  vtkRenderWindow* window = ren->GetRenderWindow();
  int hit = 0;
  if (window != nullptr && window->GetStereoRender() != 0 &&
      window->GetStereoType() == VTK_STEREO_SPLITVIEWPORT_HORIZONTAL) {
    // Side by side: the ray of the eye that the cursor's half shows, with that eye's stereo
    // shear (VTK's own Pick would use the centre ray, which misses the shear: points off the
    // focal plane then land a few pixels off, the two halves in opposite directions).
    double nearPoint[3], farPoint[3];
    if (!sideBySideRay(ren, x, y, nearPoint, farPoint)) return false;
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
