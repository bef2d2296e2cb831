// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/structure_monitor.h"

#include <algorithm>
#include <cmath>

#include "tetdrill/core/error.h"

namespace tetdrill::core {

const char* warningLevelName(WarningLevel level) {
  switch (level) {
    case WarningLevel::Clear:
      return "clear";
    case WarningLevel::Approaching:
      return "approaching";
    case WarningLevel::InsideMargin:
      return "inside_margin";
    case WarningLevel::Touching:
      return "touching";
  }
  return "clear";
}

WarningLevel classifyDistance(double distanceMm, double marginMm) {
  if (distanceMm <= 0.0) return WarningLevel::Touching;
  if (distanceMm < marginMm) return WarningLevel::InsideMargin;
  if (distanceMm < 2.0 * marginMm) return WarningLevel::Approaching;
  return WarningLevel::Clear;
}

namespace {

Vec3 along(const Capsule& c, double s) {
  return {c.a[0] + s * (c.b[0] - c.a[0]), c.a[1] + s * (c.b[1] - c.a[1]),
          c.a[2] + s * (c.b[2] - c.a[2])};
}

}  // namespace

BurrDistance burrDistance(const DistanceField& field, const Capsule& burr) {
  BurrDistance out;
  if (field.empty()) return out;
  const auto& sp = field.grid().spacing;
  const double h = 0.5 * std::min({sp[0], sp[1], sp[2]});
  const double len = std::sqrt((burr.b[0] - burr.a[0]) * (burr.b[0] - burr.a[0]) +
                               (burr.b[1] - burr.a[1]) * (burr.b[1] - burr.a[1]) +
                               (burr.b[2] - burr.a[2]) * (burr.b[2] - burr.a[2]));
  // Samples at most half a voxel apart (at most 512), then a golden-section refinement around
  // the best sample: the field is 1-Lipschitz, so this misses at most the interpolation error.
  const int n = std::clamp(static_cast<int>(std::ceil(len / h)), 1, 512);
  double best = std::numeric_limits<double>::infinity();
  int bestK = 0;
  for (int k = 0; k <= n; ++k) {
    const double d = field.distance(along(burr, static_cast<double>(k) / n));
    if (d < best) {
      best = d;
      bestK = k;
    }
  }
  double s = static_cast<double>(bestK) / n;
  if (n > 1 || len > 0) {
    double lo = std::max(0.0, (bestK - 1.0) / n), hi = std::min(1.0, (bestK + 1.0) / n);
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
    double f1 = field.distance(along(burr, x1)), f2 = field.distance(along(burr, x2));
    for (int it = 0; it < 24; ++it) {
      if (f1 < f2) {
        hi = x2;
        x2 = x1;
        f2 = f1;
        x1 = hi - g * (hi - lo);
        f1 = field.distance(along(burr, x1));
      } else {
        lo = x1;
        x1 = x2;
        f1 = f2;
        x2 = lo + g * (hi - lo);
        f2 = field.distance(along(burr, x2));
      }
    }
    const double sm = 0.5 * (lo + hi);
    const double fm = field.distance(along(burr, sm));
    if (fm < best) s = sm;
  }
  out.burrCentre = along(burr, s);
  const DistanceSample ds = field.sample(out.burrCentre);
  out.distanceMm = ds.distanceMm - burr.radius;
  const double gl = std::sqrt(ds.gradient[0] * ds.gradient[0] + ds.gradient[1] * ds.gradient[1] +
                              ds.gradient[2] * ds.gradient[2]);
  for (int a = 0; a < 3; ++a) {
    out.awayDirection[a] = gl > 0 ? ds.gradient[a] / gl : 0.0;
    out.closestPoint[a] = out.burrCentre[a] - ds.distanceMm * out.awayDirection[a];
  }
  return out;
}

StructureMonitor::StructureMonitor(std::vector<Structure> structures)
    : structures_(std::move(structures)) {
  for (const auto& s : structures_) {
    if (!s.field || s.field->empty()) {
      throw InputError("structure '" + s.name + "': no distance field");
    }
    if (!(s.marginMm > 0.0) || !std::isfinite(s.marginMm)) {
      throw InputError("structure '" + s.name + "': the margin must be > 0 mm");
    }
  }
  closest_.resize(structures_.size());
  levels_.assign(structures_.size(), WarningLevel::Clear);
  scratch_.resize(structures_.size());
}

void StructureMonitor::measure(const Capsule& burr, std::span<BurrDistance> out) const {
  const std::size_t n = std::min(out.size(), structures_.size());
  for (std::size_t i = 0; i < n; ++i) out[i] = burrDistance(*structures_[i].field, burr);
}

double StructureMonitor::marginClearance(const Capsule& burr, int* which) const {
  double best = std::numeric_limits<double>::infinity();
  if (which != nullptr) *which = -1;
  for (std::size_t i = 0; i < structures_.size(); ++i) {
    const double c = burrDistance(*structures_[i].field, burr).distanceMm - structures_[i].marginMm;
    if (c < best) {
      best = c;
      if (which != nullptr) *which = static_cast<int>(i);
    }
  }
  return best;
}

bool StructureMonitor::withinAnyMargin(const Vec3& p) const {
  for (const auto& s : structures_) {
    if (s.field->distance(p) < s.marginMm) return true;
  }
  return false;
}

WarningLevel StructureMonitor::observe(std::size_t step, const Capsule& burr) {
  // A step longer than a quarter of the smallest margin is watched in pieces, in order, so that
  // no level is skipped between two steps (the events keep the step's index).
  double minMargin = std::numeric_limits<double>::infinity();
  for (const auto& s : structures_) minMargin = std::min(minMargin, s.marginMm);
  const double len = std::sqrt((burr.b[0] - burr.a[0]) * (burr.b[0] - burr.a[0]) +
                               (burr.b[1] - burr.a[1]) * (burr.b[1] - burr.a[1]) +
                               (burr.b[2] - burr.a[2]) * (burr.b[2] - burr.a[2]));
  const int pieces = std::clamp(static_cast<int>(std::ceil(len / (0.25 * minMargin))), 1, 256);
  WarningLevel highest = WarningLevel::Clear;
  for (int k = 0; k < pieces; ++k) {
    const Capsule piece{along(burr, static_cast<double>(k) / pieces),
                        along(burr, static_cast<double>(k + 1) / pieces), burr.radius};
    highest = std::max(highest, observePiece(step, piece));
  }
  return highest;
}

WarningLevel StructureMonitor::observePiece(std::size_t step, const Capsule& burr) {
  measure(burr, scratch_);
  WarningLevel highest = WarningLevel::Clear;
  for (std::size_t i = 0; i < structures_.size(); ++i) {
    const BurrDistance& d = scratch_[i];
    ClosestApproach& c = closest_[i];
    if (!c.measured || d.distanceMm < c.distanceMm) {
      c.measured = true;
      c.distanceMm = d.distanceMm;
      c.step = step;
      c.burrCentre = d.burrCentre;
      c.closestPoint = d.closestPoint;
    }
    const WarningLevel lv = classifyDistance(d.distanceMm, structures_[i].marginMm);
    if (lv != levels_[i]) {
      events_.push_back({step, i, lv, levels_[i], d.distanceMm, d.burrCentre});
      levels_[i] = lv;
    }
    highest = std::max(highest, lv);
  }
  return highest;
}

}  // namespace tetdrill::core
