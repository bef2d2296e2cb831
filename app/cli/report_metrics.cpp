// SPDX-License-Identifier: AGPL-3.0-or-later
#include "report_metrics.h"

#include <algorithm>
#include <cmath>
#include <unordered_set>

#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::cli {

namespace {

using Tet = std::array<core::Vec3, 4>;

core::Vec3 centroid(const Tet& t) {
  core::Vec3 c{};
  for (const auto& v : t) c = core::add(c, v);
  return core::scale(c, 0.25);
}

double volume(const Tet& t) { return std::abs(core::signedVolume(t[0], t[1], t[2], t[3])); }

struct Walk {
  const std::unordered_set<std::uint64_t>& leaves;
  const std::unordered_set<std::uint64_t>& ancestors;
  std::uint32_t root;
  const std::function<void(std::uint32_t, double, const core::Vec3&)>& visit;

  void node(std::uint64_t index, const Tet& t) const {
    if (leaves.count(index) != 0) return;  // remains
    if (ancestors.count(index) == 0) {     // nothing below remains: removed as a whole
      visit(root, volume(t), centroid(t));
      return;
    }
    for (int c = 0; c < 8; ++c) {
      Tet child;
      for (int k = 0; k < 4; ++k) {
        const core::scheme::VertexPair p = core::scheme::kChildVertices[c][k];
        child[k] = p.a == p.b ? t[p.a] : core::mid(t[p.a], t[p.b]);
      }
      node(core::scheme::childIndex(index, c), child);
    }
  }
};

}  // namespace

void forEachRemovedNode(
    const core::HierarchicalMesh& mesh,
    const std::function<void(std::uint32_t, double, const core::Vec3&)>& visit) {
  const core::TetMesh& roots = mesh.rootMesh();
  const core::SubTetMesh sub = mesh.remainingSubTets();
  std::vector<std::unordered_set<std::uint64_t>> leaves(roots.numTets());
  std::vector<std::unordered_set<std::uint64_t>> ancestors(roots.numTets());
  for (std::size_t i = 0; i < sub.tets.size(); ++i) {
    const std::uint32_t r = sub.rootId[i];
    std::uint64_t n = sub.nodeIndex[i];
    leaves[r].insert(n);
    while (n != 0) {
      n = core::scheme::parentIndex(n);
      if (!ancestors[r].insert(n).second) break;
    }
  }
  for (std::uint32_t r = 0; r < roots.numTets(); ++r) {
    const auto& ids = roots.tets[r];
    const Tet t = {roots.point(ids[0]), roots.point(ids[1]), roots.point(ids[2]),
                   roots.point(ids[3])};
    Walk{leaves[r], ancestors[r], r, visit}.node(0, t);
  }
}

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
  forEachRemovedNode(finalMesh, [&](std::uint32_t root, double v, const core::Vec3& c) {
    labels[labelOf(root)].removedMm3 += v;
    if (monitor == nullptr) return;
    for (std::size_t j = 0; j < st.size(); ++j) {
      if (monitor->structures()[j].field->distance(c) < st[j].marginMm) {
        st[j].removedWithinMarginMm3 += v;
      }
    }
  });
  for (const auto& [label, lv] : labels) m.byLabel.push_back(lv);
  m.structures = std::move(st);
  m.events = rec.events;
  return m;
}

}  // namespace tetdrill::cli
