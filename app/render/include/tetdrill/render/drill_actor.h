// SPDX-License-Identifier: AGPL-3.0-or-later
// The drill shown in a BoneScene: a burr (sphere), its shaft and the handpiece (cylinders).
#pragma once
#include <memory>

#include "tetdrill/core/tet_mesh.h"

class vtkRenderer;

namespace tetdrill::render {

/// Where the drill is: burr centre, the direction from the burr towards the handle, burr radius.
struct DrillPose {
  core::Vec3 center{};
  core::Vec3 axis{0.0, 0.0, 1.0};
  double burrRadius = 1.0;
  bool spinning = false;
  /// Angle of the fluted burr about its axis (degrees); the GUI advances it while spinning.
  double spinAngleDeg = 0.0;
};

/// The three actors of the drill in one renderer (not pickable, hidden until placed). They are
/// built in a local frame where the burr centre is the origin and the axis towards the handle is
/// +y; one user transform places all three, and the burr spins about its own axis before that.
class DrillActor {
 public:
  /// Adds the (hidden) actors to `renderer`, which must outlive the drill.
  explicit DrillActor(vtkRenderer* renderer);
  ~DrillActor();
  DrillActor(const DrillActor&) = delete;
  DrillActor& operator=(const DrillActor&) = delete;

  /// Places the drill (sizes follow the burr radius, the burr turns gold while spinning) and
  /// shows it.
  void setPose(const DrillPose& pose);
  /// Shows or hides the drill.
  void setVisible(bool visible);
  [[nodiscard]] bool visible() const;

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

}  // namespace tetdrill::render
