// SPDX-License-Identifier: AGPL-3.0-or-later
// The scenes and measurements of the microscope and stereo tests (EGL and X11): a known sphere
// in front of the focal plane, foreground masks against a background-only render, the
// horizontal shift that best aligns two masks.
#pragma once
#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPolyDataMapper.h>
#include <vtkRenderer.h>
#include <vtkSphereSource.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "render_scenes.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/camera_presets.h"
#include "tetdrill/render/offscreen.h"

namespace tetdrill::test {

/// The known object: a sphere of kSphereRadiusMm at the origin; the microscope looks straight
/// down (-z) at a focus kSphereDepthMm behind it, so the sphere is nearer than the focal plane
/// and the two eyes see it shifted horizontally (crossed disparity).
inline constexpr double kSphereRadiusMm = 1.0;
inline constexpr double kSphereDepthMm = 10.0;

inline render::MicroscopeView sphereView(double zoom, double depth = kSphereDepthMm) {
  render::MicroscopeView v;
  v.zoom = zoom;
  v.focus = {0.0, 0.0, -depth};
  v.directionOfProjection = {0.0, 0.0, -1.0};
  v.viewUp = {0.0, 1.0, 0.0};
  return v;
}

/// Adds the sphere to `scene` (the BoneScene's own renderer).
inline void addSphere(render::BoneScene& scene) {
  vtkNew<vtkSphereSource> src;
  src->SetRadius(kSphereRadiusMm);
  src->SetThetaResolution(64);
  src->SetPhiResolution(64);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputConnection(src->GetOutputPort());
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  scene.renderer()->AddActor(actor);
}

/// The sphere's diameter on the image (pixels) by the field-of-view model: the view's height
/// spans the field, and the sphere lies `depth` nearer than the focus.
inline double expectedSpherePixels(double zoom, int imageHeight, double depth = kSphereDepthMm) {
  const double d = render::kMicroscopeWorkingDistanceMm;
  return 2.0 * kSphereRadiusMm * d / (d - depth) / render::microscopeFieldMm(zoom) * imageHeight;
}

/// The horizontal disparity between the eyes (pixels) that the model predicts for the sphere:
/// each eye is turned by half the eye angle about the focus.
inline double expectedDisparityPixels(double zoom, int imageHeight, double depth = kSphereDepthMm) {
  const double d = render::kMicroscopeWorkingDistanceMm;
  const double half = 0.5 * render::microscopeEyeAngleDeg() * 3.14159265358979323846 / 180.0;
  return 2.0 * depth * std::sin(half) * d / (d - depth) / render::microscopeFieldMm(zoom) *
         imageHeight;
}

/// A binary image: 1 where a channel of `img` (0..2, or -1 for any) differs from `background`
/// by more than 30 levels, inside the columns [x0, x0 + width).
struct Mask {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> on;
  [[nodiscard]] bool at(int x, int y) const {
    return x >= 0 && x < width && y >= 0 && y < height && on[std::size_t(y) * width + x] != 0;
  }
  [[nodiscard]] std::size_t count() const {
    return static_cast<std::size_t>(std::count(on.begin(), on.end(), std::uint8_t{1}));
  }
};

inline Mask foreground(const render::RgbImage& img, const render::RgbImage& background, int channel,
                       int x0, int width) {
  Mask m;
  m.width = width;
  m.height = img.height;
  m.on.assign(std::size_t(width) * img.height, 0);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < width; ++x) {
      const std::size_t i = 3 * (std::size_t(y) * img.width + x0 + x);
      int worst = 0;
      for (int c = 0; c < 3; ++c) {
        if (channel >= 0 && c != channel) continue;
        worst = std::max(worst, std::abs(int(img.rgb[i + c]) - int(background.rgb[i + c])));
      }
      m.on[std::size_t(y) * width + x] = worst > 30 ? 1 : 0;
    }
  return m;
}

/// Extent of a mask: columns and rows that hold a set pixel (max - min + 1; 0 when empty).
struct Extent {
  int width = 0;
  int height = 0;
  double centreX = 0.0;
};

inline Extent extent(const Mask& m) {
  int x0 = m.width, x1 = -1, y0 = m.height, y1 = -1;
  for (int y = 0; y < m.height; ++y)
    for (int x = 0; x < m.width; ++x)
      if (m.at(x, y)) {
        x0 = std::min(x0, x);
        x1 = std::max(x1, x);
        y0 = std::min(y0, y);
        y1 = std::max(y1, y);
      }
  if (x1 < 0) return {};
  return {x1 - x0 + 1, y1 - y0 + 1, 0.5 * (x0 + x1)};
}

/// Pixels set in exactly one of `a` and `b` shifted right by `dx`.
inline std::size_t mismatch(const Mask& a, const Mask& b, int dx) {
  std::size_t n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) n += a.at(x, y) != b.at(x - dx, y) ? 1 : 0;
  return n;
}

/// The shift in [-maxShift, maxShift] that moves `b` onto `a` best (the smallest shift of the
/// best ones), and the mismatch left there.
struct Shift {
  int dx = 0;
  std::size_t left = 0;
};

inline Shift bestShift(const Mask& a, const Mask& b, int maxShift = 40) {
  Shift best{0, mismatch(a, b, 0)};
  for (int s = 1; s <= maxShift; ++s)
    for (const int dx : {s, -s}) {
      const std::size_t m = mismatch(a, b, dx);
      if (m < best.left) best = {dx, m};
    }
  return best;
}

/// The cube after the known stroke under the microscope, focused where the stroke ended, rendered
/// by `backend` (the EGL and the X11 tests compare it with the same baselines).
inline render::RgbImage cubeUnderMicroscope(
    double zoom, render::StereoMode stereo, int w, int h,
    render::RenderBackend backend = render::RenderBackend::kAuto) {
  core::HierarchicalMesh mesh = cube();
  render::BoneScene scene;
  knownStroke(mesh, {&scene});
  scene.setMesh(mesh);
  render::MicroscopeView v;
  v.zoom = zoom;
  v.focus = scene.erodedCapsules().back().b;
  render::applyMicroscope(scene.renderer(), v);
  return render::renderOffscreen(scene, w, h, stereo, backend);
}

}  // namespace tetdrill::test
