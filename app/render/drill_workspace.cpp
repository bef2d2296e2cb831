// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/render/drill_workspace.h"

#include <chrono>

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
  if (!r.changedRoots.empty()) scene_.addErodedCapsule(tool);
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
  mesh_ = core::HierarchicalMesh(mesh_.rootMesh(), params);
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
