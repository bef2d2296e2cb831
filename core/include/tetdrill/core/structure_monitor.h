// SPDX-License-Identifier: AGPL-3.0-or-later
// Structures at risk (nerves, vessels, dura): the distance from the burr surface to each of them,
// three warning levels against a safety margin, the closest approach and the ordered warning
// events of a drilling run. Distances come from immutable DistanceFields (lock-free readers).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "tetdrill/core/distance_field.h"
#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::core {

/// Warning levels, ordered by severity. d = distance from the burr surface to the structure.
enum class WarningLevel : std::uint8_t {
  Clear = 0,         ///< d >= 2 * margin
  Approaching = 1,   ///< margin <= d < 2 * margin
  InsideMargin = 2,  ///< 0 < d < margin
  Touching = 3,      ///< d <= 0: the burr touches or enters the structure
};

/// "clear", "approaching", "inside_margin", "touching".
const char* warningLevelName(WarningLevel level);

/// The level of a burr-surface distance against a margin (mm).
WarningLevel classifyDistance(double distanceMm, double marginMm);

/// Default safety margin, mm.
inline constexpr double kDefaultMarginMm = 1.0;

/// One structure at risk.
struct Structure {
  std::string name;                            ///< e.g. "spinal_cord", "facial_nerve"
  std::int32_t label = 0;                      ///< its value in the label map
  std::array<std::uint8_t, 3> rgb{};           ///< display colour
  double marginMm = kDefaultMarginMm;          ///< safety margin, mm (> 0)
  std::shared_ptr<const DistanceField> field;  ///< signed distance to the structure, mm
};

/// Distance from a burr (sphere or swept capsule) to one structure.
struct BurrDistance {
  double distanceMm = std::numeric_limits<double>::infinity();  ///< burr surface to structure
  Vec3 burrCentre{};     ///< the point of the burr's axis segment where the distance is smallest
  Vec3 closestPoint{};   ///< nearest point of the structure's surface to that centre (estimate)
  Vec3 awayDirection{};  ///< unit vector pointing away from the structure at burrCentre
};

/// Distance from the capsule's surface to the structure: min over the axis segment of
/// field(x) - radius (the field's sampling makes this exact up to its interpolation error).
/// No allocation; safe to call from any number of threads at once.
BurrDistance burrDistance(const DistanceField& field, const Capsule& burr);

/// The closest approach of a run to one structure.
struct ClosestApproach {
  bool measured = false;  ///< false until the first step
  double distanceMm = std::numeric_limits<double>::infinity();
  std::size_t step = 0;  ///< 0-based step index where it happened (first such step)
  Vec3 burrCentre{};
  Vec3 closestPoint{};
};

/// A structure changed its warning level at a step.
struct WarningEvent {
  std::size_t step = 0;
  std::size_t structure = 0;  ///< index into StructureMonitor::structures()
  WarningLevel level = WarningLevel::Clear;
  WarningLevel previous = WarningLevel::Clear;
  double distanceMm = 0.0;
  Vec3 burrCentre{};
};

/// Watches a run step by step. measure() is const and allocation-free (haptic/collision threads);
/// observe() records closest approaches and events (one thread).
class StructureMonitor {
 public:
  /// Throws InputError when a structure has no field or a margin <= 0.
  explicit StructureMonitor(std::vector<Structure> structures);

  [[nodiscard]] const std::vector<Structure>& structures() const { return structures_; }
  /// Distances of the burr to every structure; out.size() must equal structures().size().
  void measure(const Capsule& burr, std::span<BurrDistance> out) const;
  /// Smallest burr distance minus that structure's margin over all structures (< 0: some margin
  /// is entered), and which structure (-1 when there are none). No allocation.
  [[nodiscard]] double marginClearance(const Capsule& burr, int* which = nullptr) const;
  /// True when the point lies within the margin of any structure (field < margin).
  [[nodiscard]] bool withinAnyMargin(const Vec3& p) const;

  /// Measures step `step` and records it; returns the highest level over all structures. A long
  /// step is measured in pieces of a quarter margin, so each level change is an event in order.
  WarningLevel observe(std::size_t step, const Capsule& burr);
  [[nodiscard]] const std::vector<ClosestApproach>& closest() const { return closest_; }
  [[nodiscard]] const std::vector<WarningEvent>& events() const { return events_; }
  [[nodiscard]] WarningLevel level(std::size_t structure) const { return levels_[structure]; }

 private:
  WarningLevel observePiece(std::size_t step, const Capsule& burr);
  std::vector<Structure> structures_;
  std::vector<ClosestApproach> closest_;
  std::vector<WarningLevel> levels_;
  std::vector<WarningEvent> events_;
  std::vector<BurrDistance> scratch_;
};

}  // namespace tetdrill::core
