// SPDX-License-Identifier: AGPL-3.0-or-later
// The drilling state behind a view: the hierarchical mesh, its undo snapshots and the scene that
// shows it. Used by tetdrill-gui (mouse strokes, replayed paths) and its benchmark.
#pragma once
#include <cstddef>
#include <deque>
#include <memory>
#include <optional>
#include <span>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/protection.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill::render {

/// Timing of one erosion step and of the surface update that follows it.
struct StepTiming {
  double erodeMs = 0.0;   ///< HierarchicalMesh::erode
  double updateMs = 0.0;  ///< BoneScene::updateRoots
  std::size_t changedRoots = 0;
  double removedVolumeMm3 = 0.0;
};

/// A mesh being drilled plus undo. Undo keeps a full copy of the HierarchicalMesh taken at the
/// start of each stroke (value semantics, hierarchical_mesh.h), at most `maxUndo` of them.
class DrillWorkspace {
 public:
  /// Shows `mesh` in `scene` (which must outlive the workspace).
  /// `erodedCapsules`: the capsules that already cut `mesh` (a reopened session), recorded in
  /// the scene before it is shown so that the cuts are shaded with their normals.
  DrillWorkspace(core::HierarchicalMesh mesh, BoneScene& scene, std::size_t maxUndo = 16,
                 std::size_t rootsPerChunk = 0, std::span<const core::Capsule> erodedCapsules = {});

  [[nodiscard]] const core::HierarchicalMesh& mesh() const { return mesh_; }
  [[nodiscard]] BoneScene& scene() { return scene_; }

  /// Starts a stroke: remembers the current state for undo().
  void beginStroke();
  /// One erosion step with the capsule; the scene is updated for the changed roots.
  StepTiming drill(const core::Capsule& tool);
  /// The same step with material resistance (HierarchicalMesh::erode with a budget, as device
  /// sessions erode; a replayed device recording calls this). `budget` may be null.
  StepTiming drill(const core::Capsule& tool, core::ErosionBudget* budget);
  /// Restores the state before the last stroke; false when there is none.
  bool undo();
  [[nodiscard]] std::size_t undoDepth() const { return undo_.size(); }
  /// Back to the undrilled mesh with new parameters (d_max); clears undo. A carved bone (the CT
  /// carved into the hierarchy, core/carve.h) goes back to its carved state, which a copy taken
  /// when it was shown keeps; it cannot change d_max, and one opened already drilled cannot be
  /// reset (its carved state is not in the file): InputError then.
  void reset(const core::ErosionParams& params);
  /// Back to the undrilled mesh with the current parameters.
  void reset() { reset(mesh_.params()); }
  /// Safe planning (core/protection.h): from now on drilling removes only sub-tets outside every
  /// structure's margin; kept through undo, reset and device sessions (null: off).
  void setProtection(std::shared_ptr<const core::Protection> protection);
  [[nodiscard]] bool protecting() const { return protection_ != nullptr; }
  /// Volume removed so far, mm^3.
  [[nodiscard]] double removedVolumeMm3() const;

  /// Lends the mesh to a device session (a haptics Simulator owns it while its threads run); the
  /// session is one stroke, so the undo snapshot is taken first. Until returnMesh() or
  /// cancelLend(), mesh(), drill(), undo(), reset() and removedVolumeMm3() must not be used.
  [[nodiscard]] core::HierarchicalMesh lendMesh();
  /// Takes the lent mesh back after the session and shows it (every chunk rebuilt).
  void returnMesh(core::HierarchicalMesh mesh);
  /// The lent mesh was lost (the session failed to start): restores the snapshot lendMesh() took.
  void cancelLend();
  /// True between lendMesh() and returnMesh()/cancelLend().
  [[nodiscard]] bool lent() const { return lent_; }

 private:
  core::HierarchicalMesh mesh_;
  BoneScene& scene_;
  std::size_t maxUndo_;
  std::size_t rootsPerChunk_;
  struct Snapshot {
    core::HierarchicalMesh mesh;
    std::size_t capsules = 0;  ///< BoneScene::erodedCapsuleCount() at the snapshot
  };
  std::deque<Snapshot> undo_;
  std::shared_ptr<const core::Protection> protection_;
  /// The carved bone as shown (null: the mesh is its roots, reset rebuilds it from them).
  std::unique_ptr<core::HierarchicalMesh> carved_;
  bool carvedAndDrilled_ = false;  ///< shown carved and already drilled: no reset
  bool lent_ = false;
};

}  // namespace tetdrill::render
