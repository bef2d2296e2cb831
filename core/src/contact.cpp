// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/contact.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {
namespace {

Aabb boxAround(const Vec3& c, double r) {
  return Aabb{{c[0] - r, c[1] - r, c[2] - r}, {c[0] + r, c[1] + r, c[2] + r}};
}

Aabb boxOfSegment(const Vec3& p, const Vec3& q) {
  Aabb b;
  for (int d = 0; d < 3; ++d) {
    b.lo[d] = std::min(p[d], q[d]);
    b.hi[d] = std::max(p[d], q[d]);
  }
  return b;
}

bool makeTriangle(const Vec3& a, const Vec3& b, const Vec3& c, std::uint32_t root,
                  ContactTriangle& t) {
  const Vec3 n = cross(sub(b, a), sub(c, a));
  const double len = norm(n);
  if (!(len > 1e-18)) return false;
  t = ContactTriangle{a, b, c, scale(n, 1.0 / len), root};
  return true;
}

}  // namespace

Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  // Voronoi regions of the triangle's vertices, edges and face, in that order.
  const Vec3 ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;
  const Vec3 bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return add(a, scale(ab, d1 / (d1 - d3)));
  const Vec3 cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return add(a, scale(ac, d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return add(b, scale(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
  }
  const double sum = va + vb + vc;
  if (!(sum > 0.0)) return a;  // degenerate triangle
  const double denom = 1.0 / sum;
  return add(a, add(scale(ab, vb * denom), scale(ac, vc * denom)));
}

bool segmentHitsTriangle(const Vec3& p, const Vec3& q, const ContactTriangle& tri, double& s) {
  // The segment crosses the face plane (signed distances of opposite sign) and the crossing lies
  // inside the triangle (barycentric coordinates of the crossing all >= 0).
  const double dp = dot(sub(p, tri.a), tri.normal);
  const double dq = dot(sub(q, tri.a), tri.normal);
  if ((dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0)) return false;
  if (dp == dq) return false;  // in the plane: a grazing motion is not a crossing
  const double t = dp / (dp - dq);
  const Vec3 x = add(p, scale(sub(q, p), t));
  const Vec3& n = tri.normal;
  const double w0 = dot(cross(sub(tri.b, tri.a), sub(x, tri.a)), n);
  const double w1 = dot(cross(sub(tri.c, tri.b), sub(x, tri.b)), n);
  const double w2 = dot(cross(sub(tri.a, tri.c), sub(x, tri.c)), n);
  if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) return false;
  s = t;
  return true;
}

void appendContactTriangles(const SurfaceMesh& surface, std::vector<ContactTriangle>& out) {
  const auto pt = [&](std::uint32_t i) {
    return Vec3{surface.points[3 * i], surface.points[3 * i + 1], surface.points[3 * i + 2]};
  };
  for (std::size_t k = 0; k < surface.triangles.size(); ++k) {
    const auto& t = surface.triangles[k];
    const std::uint32_t root = k < surface.rootId.size() ? surface.rootId[k] : kNoTet;
    ContactTriangle ct;
    if (makeTriangle(pt(t[0]), pt(t[1]), pt(t[2]), root, ct)) out.push_back(ct);
  }
}

ActiveContact activeContactAgainst(const Vec3& centre, double radius, double searchRadius,
                                   const std::vector<const ContactTriangle*>& tris) {
  ActiveContact best;
  double bestD = std::numeric_limits<double>::infinity();
  double bestSide = 0.0;
  const ContactTriangle* bestTri = nullptr;
  const double tieEps = 1e-9 * std::max(1.0, radius);
  for (const ContactTriangle* t : tris) {
    const Vec3 q = closestPointOnTriangle(centre, t->a, t->b, t->c);
    const Vec3 dq = sub(centre, q);
    const double d = norm(dq);
    const double side = dot(dq, t->normal);
    // Near ties (the closest point on a shared edge or vertex) are decided by the face that sees
    // the centre most squarely: its plane gives the right inside/outside answer.
    if (d < bestD - tieEps || (d <= bestD + tieEps && std::abs(side) > std::abs(bestSide))) {
      bestD = std::min(d, bestD);
      bestSide = side;
      bestTri = t;
      best.closestPoint = q;
    }
  }
  if (bestTri == nullptr || bestD > searchRadius) return best;
  best.distance = bestD;
  best.root = bestTri->root;
  best.centreInside = bestSide < 0.0;
  if (best.centreInside) {
    best.inContact = true;
    best.depth = radius + bestD;
  } else {
    best.inContact = bestD < radius;
    best.depth = radius - bestD;
  }
  const Vec3 toSurface = sub(best.closestPoint, centre);
  if (bestD > 1e-12) {
    best.direction = scale(toSurface, (best.centreInside ? -1.0 : 1.0) / bestD);
  } else {
    best.direction = scale(bestTri->normal, -1.0);
  }
  return best;
}

bool firstSegmentHit(const Vec3& p, const Vec3& q, const std::vector<const ContactTriangle*>& tris,
                     double& s, const ContactTriangle*& hit) {
  hit = nullptr;
  s = std::numeric_limits<double>::infinity();
  for (const ContactTriangle* t : tris) {
    double ts = 0.0;
    if (!segmentHitsTriangle(p, q, *t, ts)) continue;
    if (ts < s || (ts == s && hit != nullptr && t->root < hit->root)) {
      s = ts;
      hit = t;
    }
  }
  return hit != nullptr;
}

// ---- BorderSurface ------------------------------------------------------------------------------

BorderSurface::BorderSurface(std::vector<Aabb> rootBoxes, double cellSizeMm)
    : boxes_(std::move(rootBoxes)),
      tris_(boxes_.size()),
      cells_(boxes_.size()),
      // An odd table about twice the number of roots keeps buckets short ([THM*03] §4).
      hash_(cellSizeMm, std::max<std::size_t>(1009, 2 * boxes_.size() + 1) | 1u,
            static_cast<std::uint32_t>(boxes_.size())) {}

BorderSurface BorderSurface::fromMesh(const HierarchicalMesh& mesh, double cellSizeMm) {
  const TetMesh& m = mesh.rootMesh();
  std::vector<Aabb> boxes(m.numTets());
  double edgeSum = 0.0;
  for (std::size_t t = 0; t < m.numTets(); ++t) {
    Aabb b{m.point(m.tets[t][0]), m.point(m.tets[t][0])};
    for (int k = 1; k < 4; ++k) {
      const Vec3 p = m.point(m.tets[t][k]);
      for (int d = 0; d < 3; ++d) {
        b.lo[d] = std::min(b.lo[d], p[d]);
        b.hi[d] = std::max(b.hi[d], p[d]);
      }
    }
    boxes[t] = b;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        edgeSum += norm(sub(m.point(m.tets[t][i]), m.point(m.tets[t][j])));
  }
  if (cellSizeMm <= 0.0) {
    cellSizeMm = m.numTets() > 0 ? edgeSum / (6.0 * static_cast<double>(m.numTets())) : 1.0;
  }
  if (!(cellSizeMm > 0.0)) cellSizeMm = 1.0;
  BorderSurface s(std::move(boxes), cellSizeMm);
  std::vector<std::uint32_t> all(m.numTets());
  for (std::uint32_t t = 0; t < all.size(); ++t) all[t] = t;
  s.update(mesh, all);
  return s;
}

void BorderSurface::update(const HierarchicalMesh& mesh,
                           const std::vector<std::uint32_t>& changedRoots) {
  // Through forEachVisibleTriangle, so that every triangle keeps its render cell (replaceCells).
  struct Sink final : VisibleTriangleSink {
    std::vector<ContactTriangle>* tris = nullptr;
    std::vector<std::uint8_t>* cells = nullptr;
    void add(const VisibleTriangle& t) override {
      ContactTriangle ct;
      if (makeTriangle(t.corners[0], t.corners[1], t.corners[2], t.root, ct)) {
        tris->push_back(ct);
        cells->push_back(static_cast<std::uint8_t>(t.cell));
      }
    }
  };
  for (std::uint32_t r : changedRoots) {
    if (r >= tris_.size()) continue;
    auto& tris = tris_[r];
    tris.clear();
    cells_[r].clear();
    if (mesh.isBorderRoot(r)) {
      Sink sink;
      sink.tris = &tris;
      sink.cells = &cells_[r];
      mesh.forEachVisibleTriangle(r, kAllRenderCells, sink);
    }
    if (tris.empty()) {
      hash_.remove(r);
    } else if (!hash_.contains(r)) {
      hash_.insert(r, boxes_[r]);
    }
  }
}

void BorderSurface::replaceCells(std::uint32_t root, std::uint64_t cells,
                                 std::span<const VisibleTriangle> triangles) {
  if (root >= tris_.size()) return;
  auto& tris = tris_[root];
  auto& cell = cells_[root];
  std::size_t w = 0;
  for (std::size_t k = 0; k < tris.size(); ++k) {
    if ((cells >> cell[k]) & 1u) continue;
    tris[w] = tris[k];
    cell[w] = cell[k];
    ++w;
  }
  tris.resize(w);
  cell.resize(w);
  for (const VisibleTriangle& t : triangles) {
    ContactTriangle ct;
    if (makeTriangle(t.corners[0], t.corners[1], t.corners[2], root, ct)) {
      tris.push_back(ct);
      cell.push_back(static_cast<std::uint8_t>(t.cell));
    }
  }
  if (tris.empty()) {
    hash_.remove(root);
  } else if (!hash_.contains(root)) {
    hash_.insert(root, boxes_[root]);
  }
}

void BorderSurface::setRootTriangles(std::uint32_t root, std::vector<ContactTriangle> triangles) {
  tris_.at(root) = std::move(triangles);
  cells_[root].assign(tris_[root].size(), 0);
  if (tris_[root].empty()) {
    hash_.remove(root);
  } else {
    hash_.insert(root, boxes_[root]);
  }
}

// ---- ContactDetector ----------------------------------------------------------------------------

const ContactResult& ContactDetector::query(const BorderSurface& surface, Tool& tool) {
  auto& samples = tool.samples();
  if (stuck_.size() != samples.size()) {
    stuck_.assign(samples.size(), Stuck{});
    result_.passive.reserve(samples.size());
  }
  result_.passive.clear();

  // Active point: candidates within the search radius of the burr centre.
  SamplePoint& burr = samples[0];
  const double searchR = burr.radius * (1.0 + std::max(0.0, params_.searchFactor));
  surface.candidates(boxAround(burr.position, searchR), cand_);
  result_.candidateRoots = cand_.size();
  triPtrs_.clear();
  for (std::uint32_t r : cand_)
    for (const ContactTriangle& t : surface.triangles(r)) triPtrs_.push_back(&t);
  result_.active = activeContactAgainst(burr.position, burr.radius, searchR, triPtrs_);
  burr.interacting = result_.active.inContact;

  // Passive points: a point stays "stuck" behind the face it crossed until it comes back out.
  for (std::size_t i = 1; i < samples.size(); ++i) {
    SamplePoint& sp = samples[i];
    Stuck& st = stuck_[i];
    if (st.on) {
      const double depth = -dot(sub(sp.position, st.point), st.normal);
      if (depth <= 0.0 || depth > params_.maxPassiveDepthMm || surface.triangles(st.root).empty()) {
        st.on = false;
      } else {
        result_.passive.push_back(
            PassiveContact{static_cast<std::uint32_t>(i), st.point, st.normal, depth, st.root});
      }
    }
    if (!st.on && sp.previousPosition != sp.position) {
      surface.candidates(boxOfSegment(sp.previousPosition, sp.position), cand_);
      triPtrs_.clear();
      for (std::uint32_t r : cand_)
        for (const ContactTriangle& t : surface.triangles(r)) triPtrs_.push_back(&t);
      double s = 0.0;
      const ContactTriangle* hit = nullptr;
      if (firstSegmentHit(sp.previousPosition, sp.position, triPtrs_, s, hit)) {
        const Vec3 motion = sub(sp.position, sp.previousPosition);
        if (dot(motion, hit->normal) < 0.0) {  // entering the material
          st.on = true;
          st.point = add(sp.previousPosition, scale(motion, s));
          st.normal = hit->normal;
          st.root = hit->root;
          const double depth = -dot(sub(sp.position, st.point), st.normal);
          result_.passive.push_back(
              PassiveContact{static_cast<std::uint32_t>(i), st.point, st.normal, depth, st.root});
        }
      }
    }
    sp.interacting = st.on;
  }
  return result_;
}

}  // namespace tetdrill::core
