// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/drill_workspace.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::render {

namespace {
double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}
}  // namespace

DrillWorkspace::DrillWorkspace(core::HierarchicalMesh mesh, BoneScene& scene, std::size_t maxUndo,
                               std::size_t rootsPerChunk,
                               std::span<const core::Capsule> erodedCapsules)
    : mesh_(std::move(mesh)), scene_(scene), maxUndo_(maxUndo), rootsPerChunk_(rootsPerChunk) {
  scene_.truncateErodedCapsules(0);
  for (const core::Capsule& c : erodedCapsules) scene_.addErodedCapsule(c);
  scene_.setMesh(mesh_, rootsPerChunk_);
  // A carved bone's undrilled state is not its roots: keep it for reset().
  const double roots = core::totalVolume(mesh_.rootMesh());
  const double initial = mesh_.initialVolumeMm3();
  const double tolerance = 1e-9 * std::max(1.0, roots);
  if (std::abs(initial - roots) > tolerance) {
    if (std::abs(mesh_.remainingVolumeMm3() - initial) <= tolerance && erodedCapsules.empty())
      carved_ = std::make_unique<core::HierarchicalMesh>(mesh_);
    else
      carvedAndDrilled_ = true;
  }
}

void DrillWorkspace::beginStroke() {
  if (maxUndo_ == 0) return;
  undo_.push_back({mesh_, scene_.erodedCapsuleCount()});
  while (undo_.size() > maxUndo_) undo_.pop_front();
}

StepTiming DrillWorkspace::drill(const core::Capsule& tool) { return drill(tool, nullptr); }

StepTiming DrillWorkspace::drill(const core::Capsule& tool, core::ErosionBudget* budget) {
  StepTiming t;
  auto t0 = std::chrono::steady_clock::now();
  const core::StepResult r = budget != nullptr ? mesh_.erode(tool, *budget) : mesh_.erode(tool);
  // What the step really cut (a budget-limited step: a thinner capsule) shades it.
  if (!r.changedRoots.empty()) scene_.addErodedCapsule(core::cutCapsule(tool, r));
  t.erodeMs = msSince(t0);
  t.changedRoots = r.changedRoots.size();
  t.removedVolumeMm3 = r.removedVolumeMm3;
  if (!r.changedRoots.empty()) {
    t0 = std::chrono::steady_clock::now();
    scene_.updateRoots(mesh_, r.changedRoots, r.changedCells);
    t.updateMs = msSince(t0);
  }
  return t;
}

bool DrillWorkspace::undo() {
  if (undo_.empty()) return false;
  mesh_ = std::move(undo_.back().mesh);
  mesh_.setProtection(protection_);
  scene_.truncateErodedCapsules(undo_.back().capsules);
  undo_.pop_back();
  scene_.setMesh(mesh_, rootsPerChunk_);
  return true;
}

void DrillWorkspace::reset(const core::ErosionParams& params) {
  if (carvedAndDrilled_)
    throw InputError(
        "reset: this carved bone was opened already drilled, and its undrilled carve is not in "
        "the file; open the carved bone again (tetdrill mesh --carve) to start over");
  if (carved_) {
    const core::ErosionParams& was = carved_->params();
    if (params.dMax != was.dMax || params.aMin != was.aMin)
      throw InputError("d_max: a carved bone keeps the d_max it was carved with (" +
                       std::to_string(was.dMax) + "); carve it again to change it");
    mesh_ = *carved_;
  } else {
    mesh_ = core::HierarchicalMesh(mesh_.rootMesh(), params);
  }
  mesh_.setProtection(protection_);
  undo_.clear();
  scene_.truncateErodedCapsules(0);
  scene_.setMesh(mesh_, rootsPerChunk_);
}

core::HierarchicalMesh DrillWorkspace::lendMesh() {
  if (lent_) throw ProcessingError("the mesh is already lent to a device session");
  // Kept even without undo (maxUndo 0): cancelLend() restores from it.
  undo_.push_back({mesh_, scene_.erodedCapsuleCount()});
  lent_ = true;
  return std::move(mesh_);
}

void DrillWorkspace::returnMesh(core::HierarchicalMesh mesh) {
  mesh_ = std::move(mesh);
  mesh_.setProtection(protection_);
  lent_ = false;
  while (undo_.size() > maxUndo_) undo_.pop_front();
  scene_.setMesh(mesh_, rootsPerChunk_);
}

void DrillWorkspace::cancelLend() {
  if (!lent_) return;
  lent_ = false;
  undo();
}

void DrillWorkspace::setProtection(std::shared_ptr<const core::Protection> protection) {
  protection_ = std::move(protection);
  mesh_.setProtection(protection_);
}

double DrillWorkspace::removedVolumeMm3() const {
  return mesh_.initialVolumeMm3() - mesh_.remainingVolumeMm3();
}

}  // namespace tetdrill::render
