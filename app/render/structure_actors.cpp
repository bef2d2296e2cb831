// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/structure_actors.h"

#include <vtkActor.h>
#include <vtkNew.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataNormals.h>
#include <vtkProperty.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>

#include <algorithm>
#include <vector>

#include "tetdrill/io/vtk_convert.h"

namespace tetdrill::render {

StructureHighlight structureHighlight(core::WarningLevel level,
                                      const std::array<std::uint8_t, 3>& rgb) {
  std::array<double, 3> own{};
  for (int k = 0; k < 3; ++k) own[k] = rgb[k] / 255.0;
  double blend = 0.0;
  std::array<double, 3> warm = kApproachingRgb;
  StructureHighlight h;
  switch (level) {
    case core::WarningLevel::Clear:
      h.opacity = 0.35;
      h.ghostOpacity = 0.12;
      break;
    case core::WarningLevel::Approaching:
      blend = 0.4;
      h.opacity = 0.55;
      h.ghostOpacity = 0.25;
      break;
    case core::WarningLevel::InsideMargin:
      blend = 0.7;
      warm = kInsideMarginRgb;
      h.opacity = 0.75;
      h.ghostOpacity = 0.4;
      break;
    case core::WarningLevel::Touching:
      blend = 1.0;
      warm = kTouchingRgb;
      h.opacity = 0.9;
      h.ghostOpacity = 0.55;
      break;
  }
  for (int k = 0; k < 3; ++k) h.rgb[k] = (1.0 - blend) * own[k] + blend * warm[k];
  h.ghostRgb = level == core::WarningLevel::Clear ? own : warm;
  return h;
}

namespace {

/// Smooth point normals (the surfaces are closed and smoothed; no feature edges to keep).
vtkSmartPointer<vtkPolyData> shaded(const core::SurfaceMesh& surface) {
  vtkSmartPointer<vtkPolyData> poly = io::toPolyData(surface);
  auto out = vtkSmartPointer<vtkPolyData>::New();
  if (poly->GetNumberOfCells() == 0) {
    out->ShallowCopy(poly);
    return out;
  }
  vtkNew<vtkPolyDataNormals> normals;
  normals->SetInputData(poly);
  normals->SplittingOff();
  normals->ConsistencyOn();
  normals->ComputePointNormalsOn();
  normals->ComputeCellNormalsOff();
  normals->Update();
  out->ShallowCopy(normals->GetOutput());
  return out;
}

struct Entry {
  std::array<std::uint8_t, 3> rgb{};
  vtkSmartPointer<vtkActor> surface;
  vtkSmartPointer<vtkActor> ghost;
  core::WarningLevel level = core::WarningLevel::Clear;
  bool visible = true;
  std::size_t triangles = 0;
};

vtkSmartPointer<vtkActor> makeActor(vtkPolyData* poly) {
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->ScalarVisibilityOff();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->PickableOff();
  actor->GetProperty()->SetInterpolationToPhong();
  actor->GetProperty()->SetSpecular(0.3);
  actor->GetProperty()->SetSpecularPower(30.0);
  actor->GetProperty()->BackfaceCullingOn();  // one layer of a closed surface, not two
  return actor;
}

void apply(const Entry& e) {
  const StructureHighlight h = structureHighlight(e.level, e.rgb);
  e.surface->GetProperty()->SetColor(h.rgb[0], h.rgb[1], h.rgb[2]);
  e.ghost->GetProperty()->SetColor(h.ghostRgb[0], h.ghostRgb[1], h.ghostRgb[2]);
  for (vtkActor* a : {e.surface.Get(), e.ghost.Get()}) a->SetVisibility(e.visible);
  e.surface->GetProperty()->SetOpacity(h.opacity);
  e.ghost->GetProperty()->SetOpacity(h.ghostOpacity);
}

}  // namespace

struct StructureActors::Impl {
  vtkRenderer* renderer = nullptr;
  vtkNew<vtkRenderer> overlay;
  std::vector<Entry> entries;
};

StructureActors::StructureActors(vtkRenderer* renderer) : impl_(std::make_unique<Impl>()) {
  impl_->renderer = renderer;
  vtkRenderer* o = impl_->overlay;
  o->SetLayer(1);
  o->InteractiveOff();
  o->SetActiveCamera(renderer->GetActiveCamera());
}

StructureActors::~StructureActors() { clear(); }

vtkRenderer* StructureActors::overlay() const { return impl_->overlay; }

void StructureActors::clear() {
  for (const Entry& e : impl_->entries) {
    impl_->renderer->RemoveActor(e.surface);
    impl_->overlay->RemoveActor(e.ghost);
  }
  impl_->entries.clear();
}

void StructureActors::setStructures(std::span<const StructureSurface> structures) {
  clear();
  // The bone renderer's camera may have been replaced since construction.
  impl_->overlay->SetActiveCamera(impl_->renderer->GetActiveCamera());
  for (const StructureSurface& s : structures) {
    Entry e;
    e.rgb = s.rgb;
    e.triangles = s.surface.triangles.size();
    const vtkSmartPointer<vtkPolyData> poly = shaded(s.surface);
    e.surface = makeActor(poly);
    e.ghost = makeActor(poly);
    // The ghost is flat and unlit-looking, so that it reads as "behind the bone".
    e.ghost->GetProperty()->SetAmbient(0.6);
    e.ghost->GetProperty()->SetDiffuse(0.4);
    e.ghost->GetProperty()->SetSpecular(0.0);
    apply(e);
    impl_->renderer->AddActor(e.surface);
    impl_->overlay->AddActor(e.ghost);
    impl_->entries.push_back(std::move(e));
  }
}

std::size_t StructureActors::count() const { return impl_->entries.size(); }

void StructureActors::setVisible(std::size_t i, bool visible) {
  Entry& e = impl_->entries.at(i);
  e.visible = visible;
  apply(e);
}

bool StructureActors::visible(std::size_t i) const { return impl_->entries.at(i).visible; }

void StructureActors::setLevel(std::size_t i, core::WarningLevel level) {
  Entry& e = impl_->entries.at(i);
  if (e.level == level) return;
  e.level = level;
  apply(e);
}

core::WarningLevel StructureActors::level(std::size_t i) const {
  return impl_->entries.at(i).level;
}

std::size_t StructureActors::triangleCount(std::size_t i) const {
  return impl_->entries.at(i).triangles;
}

}  // namespace tetdrill::render
