// SPDX-License-Identifier: AGPL-3.0-or-later
// The numbers of `tetdrill report` (no VTK, no Qt): duration, path length, removed volume (total
// and per bone label), force statistics and per structure the closest approach, the time inside
// the margin and the volume drilled within it. Times: a step covers (previous t, t] (the first:
// (startS, t]); a step's force and distance hold over its interval.
#pragma once
#include <array>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/recording.h"
#include "tetdrill/core/structure_monitor.h"

namespace tetdrill::cli {

/// Default threshold of "excessive force", N (commanded force above it; the default device
/// limit is 3 N, so 2 N is pressing two thirds of what the device can push back).
inline constexpr double kDefaultExcessiveForceN = 2.0;

/// What the input could say: a recording has times (and forces when it says so); a GUI session
/// file has neither, only the capsules that cut the bone.
struct ReportAvailability {
  bool times = true;
  bool forces = true;
  bool stepVolumes = true;  ///< per-step removed volumes (a session has only the total)
};

struct StructureReport {
  std::string name;
  std::int32_t label = 0;
  std::array<std::uint8_t, 3> rgb{};
  double marginMm = 0.0;
  bool measured = false;
  double closestMm = std::numeric_limits<double>::infinity();
  std::size_t closestStep = 0;
  double closestTimeS = 0.0;
  core::Vec3 closestBurrCentre{}, closestPoint{};
  double timeInsideMarginS = 0.0;
  double removedWithinMarginMm3 =
      0.0;                         ///< removed volume within the margin (volumeWithinMarginMm3)
  std::vector<double> distanceMm;  ///< per step: burr surface to structure
};

struct LabelVolume {
  std::int32_t label = 0;  ///< the root tets' material (bone label; 0: bone by HU alone)
  double initialMm3 = 0.0;
  double removedMm3 = 0.0;
};

struct ReportMetrics {
  ReportAvailability available;
  std::size_t steps = 0;
  double startS = 0.0, endS = 0.0, durationS = 0.0;
  double pathLengthMm = 0.0;  ///< sum of the swept burr segments' lengths
  double initialVolumeMm3 = 0.0;
  double removedMm3 = 0.0;                   ///< initial - remaining of the final mesh
  std::vector<LabelVolume> byLabel;          ///< ascending label
  double maxForceN = 0.0, meanForceN = 0.0;  ///< |F|; mean weighted by step interval
  double excessiveForceN = kDefaultExcessiveForceN;
  double excessiveForceTimeS = 0.0;          ///< total interval of steps with |F| > excessiveForceN
  std::vector<double> timesS;                ///< per step (the step index where there are no times)
  std::vector<double> forceN;                ///< per step |F|
  std::vector<double> removedCumulativeMm3;  ///< per step
  std::vector<StructureReport> structures;
  std::vector<core::RecordedEvent> events;
};

/// Computes the report of `rec` (steps, times, forces) given the final mesh of the session and,
/// when structures are known, a monitor that observed every step (closest approach, events).
ReportMetrics computeReport(const core::Recording& rec, const ReportAvailability& available,
                            const core::HierarchicalMesh& finalMesh,
                            const core::StructureMonitor* monitor, double excessiveForceN);

}  // namespace tetdrill::cli
