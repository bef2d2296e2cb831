// SPDX-License-Identifier: AGPL-3.0-or-later
#include "report_metrics.h"

#include <algorithm>
#include <cmath>

#include "tetdrill/core/protection.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::cli {

ReportMetrics computeReport(const core::Recording& rec, const ReportAvailability& available,
                            const core::HierarchicalMesh& finalMesh,
                            const core::StructureMonitor* monitor, double excessiveForceN) {
  ReportMetrics m;
  m.available = available;
  m.steps = rec.steps.size();
  m.excessiveForceN = excessiveForceN;
  const std::size_t n = rec.steps.size();
  m.startS = available.times ? rec.header.startS : 0.0;
  std::vector<double> dt(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const core::RecordedStep& s = rec.steps[i];
    m.timesS.push_back(available.times ? s.tS : static_cast<double>(i));
    if (available.times) dt[i] = std::max(0.0, s.tS - (i == 0 ? m.startS : rec.steps[i - 1].tS));
    m.pathLengthMm += core::dist(s.burr.a, s.burr.b);
    m.forceN.push_back(core::norm(s.forceN));
    m.removedCumulativeMm3.push_back(s.cumulativeMm3);
  }
  m.endS = n > 0 && available.times ? rec.steps.back().tS : m.startS;
  m.durationS = m.endS - m.startS;
  double weighted = 0.0, total = 0.0, plain = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double f = m.forceN[i];
    m.maxForceN = std::max(m.maxForceN, f);
    weighted += f * dt[i];
    total += dt[i];
    plain += f;
    if (f > excessiveForceN) m.excessiveForceTimeS += dt[i];
  }
  m.meanForceN = total > 0 ? weighted / total : (n > 0 ? plain / static_cast<double>(n) : 0.0);

  // Volumes: per root, grouped by the root's material (the bone label from `mesh --structures`).
  const core::TetMesh& roots = finalMesh.rootMesh();
  m.initialVolumeMm3 = finalMesh.initialVolumeMm3();
  m.removedMm3 = m.initialVolumeMm3 - finalMesh.remainingVolumeMm3();
  std::map<std::int32_t, LabelVolume> labels;
  auto labelOf = [&](std::uint32_t r) { return r < roots.material.size() ? roots.material[r] : 0; };
  for (std::uint32_t r = 0; r < roots.numTets(); ++r) {
    const auto& ids = roots.tets[r];
    LabelVolume& lv = labels[labelOf(r)];
    lv.label = labelOf(r);
    lv.initialMm3 += std::abs(core::signedVolume(roots.point(ids[0]), roots.point(ids[1]),
                                                 roots.point(ids[2]), roots.point(ids[3])));
  }
  std::vector<StructureReport> st;
  if (monitor != nullptr) {
    for (std::size_t j = 0; j < monitor->structures().size(); ++j) {
      const core::Structure& s = monitor->structures()[j];
      const core::ClosestApproach& c = monitor->closest()[j];
      StructureReport r;
      r.name = s.name;
      r.label = s.label;
      r.rgb = s.rgb;
      r.marginMm = s.marginMm;
      r.measured = c.measured;
      r.closestMm = c.distanceMm;
      r.closestStep = c.step;
      r.closestTimeS = c.step < m.timesS.size() ? m.timesS[c.step] : 0.0;
      r.closestBurrCentre = c.burrCentre;
      r.closestPoint = c.closestPoint;
      for (std::size_t i = 0; i < n; ++i) {
        const double d = core::burrDistance(*s.field, rec.steps[i].burr).distanceMm;
        r.distanceMm.push_back(d);
        if (d < s.marginMm) r.timeInsideMarginS += dt[i];
      }
      st.push_back(std::move(r));
    }
  }
  // The cavity: the erased leaves themselves (HierarchicalMesh::removedSubTets), per root's label;
  // per structure the part within its margin as `drill --stats` measures it (protection.h).
  const core::SubTetMesh removed = finalMesh.removedSubTets();
  for (std::size_t i = 0; i < removed.tets.size(); ++i) {
    const auto& t = removed.tets[i];
    auto p = [&](int k) {
      const std::size_t v = 3 * static_cast<std::size_t>(t[k]);
      return core::Vec3{removed.points[v], removed.points[v + 1], removed.points[v + 2]};
    };
    labels[labelOf(removed.rootId[i])].removedMm3 +=
        std::abs(core::signedVolume(p(0), p(1), p(2), p(3)));
  }
  if (monitor != nullptr && !st.empty()) {
    const core::Protection zones(monitor->structures());
    for (std::size_t j = 0; j < st.size(); ++j) {
      st[j].removedWithinMarginMm3 =
          core::volumeWithinMarginMm3(zones, j, removed.points, removed.tets);
    }
  }
  for (const auto& [label, lv] : labels) m.byLabel.push_back(lv);
  m.structures = std::move(st);
  m.events = rec.events;
  return m;
}

}  // namespace tetdrill::cli
