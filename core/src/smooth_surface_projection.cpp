// SPDX-License-Identifier: AGPL-3.0-or-later
// True cut surfaces (smooth_surface.h), part 1: the boundary of the swept region (the union of
// capsules: signed distance and constrained projection) and the per-vertex rule (SmoothProjector:
// cut vertices onto that boundary, rim vertices within the original surface).
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "smooth_surface_internal.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

using smooth_detail::freeBasis;
using smooth_detail::normalized;
using smooth_detail::perpendicular;

namespace {

constexpr double kSnap = 1e-9;  // barycentric weights below this are exactly 0 (lattice points)

// Distance from p to the segment [a, a + ab] (|ab|^2 = l2) and the closest point. Inlined (the
// scans call it per capsule: the call and the closest point through memory cost a quarter of a
// projection).
[[gnu::always_inline]] inline double segmentDistanceOf(const Vec3& p, const Vec3& a, const Vec3& ab,
                                                       double l2, Vec3& closest) {
  double t = 0.0;
  if (l2 > 0) t = std::clamp(dot(sub(p, a), ab) / l2, 0.0, 1.0);
  closest = add(a, scale(ab, t));
  return dist(p, closest);
}
// The same for a capsule's axis [a, b].
double segmentDistance(const Vec3& p, const Capsule& c, Vec3& closest) {
  const Vec3 ab = sub(c.b, c.a);
  return segmentDistanceOf(p, c.a, ab, norm2(ab), closest);
}

// static_cast<long long>(std::floor(x)) for finite x within the range of long long, without the
// call into libm (x86-64 has no rounding instruction before SSE4.1): the grid look-up starts
// every projection, and three calls serialise its divisions.
[[gnu::always_inline]] inline long long floorIndex(double x) {
  const auto i = static_cast<long long>(x);  // truncated towards zero
  return static_cast<double>(i) > x ? i - 1 : i;
}

// Whether `basis` is the three axes bit for bit (-0 is not 0 here), inlined: a call to memcmp
// cost a tenth of a projection.
[[gnu::always_inline]] inline bool isAxes(const std::array<Vec3, 3>& basis) {
  bool same = true;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      same &= std::bit_cast<std::uint64_t>(basis[i][j]) ==
              std::bit_cast<std::uint64_t>(i == j ? 1.0 : 0.0);
  }
  return same;
}

// Margin (mm) of the bound test against rounding: the bound and the distance are computed in
// double, each off by far less than this for coordinates below 1e6 mm.
constexpr double kBoundTol = 1e-6;

// distanceAmong scans lists up to this long plainly (the bounds cost more than they skip).
constexpr std::size_t kPlainScanIds = 4;

std::array<double, 4> capsuleBound(const Capsule& c) {
  const Vec3 m = scale(add(c.a, c.b), 0.5);
  return {m[0], m[1], m[2], 0.5 * dist(c.a, c.b) + c.radius};
}

// True when the capsule with bound `b` has signed distance > limit at p for sure:
// d_C(p) >= |p - mid| - (half length + radius).
bool beyond(const Vec3& p, const std::array<double, 4>& b, double limit) {
  const double lim = limit + b[3] + kBoundTol;
  if (lim < 0.0) return true;
  const double dx = p[0] - b[0], dy = p[1] - b[1], dz = p[2] - b[2];
  return dx * dx + dy * dy + dz * dz > lim * lim;
}

}  // namespace

void SmoothProjector::PlaneSet::add(const Vec3& m) {
  for (int k = 0; k < count; ++k) {
    if (dot(n[k], m) > 1.0 - 1e-9) return;
  }
  if (count < 3) n[count++] = m;  // a fourth plane changes nothing read (count stays 3)
}

// ---- SweptBoundary -----------------------------------------------------------------------

[[gnu::always_inline]] inline Vec3 SweptBoundary::direction(const Nearest& nearest) const {
  return nearest.n > 1e-12 ? scale(nearest.v, 1.0 / nearest.n)
                           : perpendicular(segments_[nearest.id].ab);
}

// The grid look-up, inlined into every query (a call each cost more than the look-up).
[[gnu::always_inline]] inline std::size_t SweptBoundary::slotOf(long long key) const {
  // A full 64-bit mixer: the keys differ in a few bits far apart.
  auto u = static_cast<std::uint64_t>(key);
  u ^= u >> 31;
  u *= 0x7FB5D329728EA185ull;
  u ^= u >> 27;
  u *= 0x81DADEF4BC2DD44Dull;
  u ^= u >> 33;
  const std::size_t mask = grid_.size() - 1;
  std::size_t i = u & mask;
  while (!grid_[i].ids.empty() && grid_[i].key != key) i = (i + 1) & mask;
  return i;
}

[[gnu::always_inline]] inline long long SweptBoundary::key(long long i, long long j,
                                                           long long k) const {
  constexpr long long kOff = 1LL << 20;
  return ((i + kOff) << 42) ^ ((j + kOff) << 21) ^ (k + kOff);
}

[[gnu::always_inline]] inline const std::vector<std::uint32_t>* SweptBoundary::cellOf(
    const Vec3& p) const {
  if (capsules_.empty() || grid_.empty()) return nullptr;
  const GridCell& g = grid_[slotOf(
      key(floorIndex(p[0] / cell_), floorIndex(p[1] / cell_), floorIndex(p[2] / cell_)))];
  return g.ids.empty() ? nullptr : &g.ids;
}

SweptBoundary::SweptBoundary(std::span<const Capsule> capsules, double reach) : reach_(reach) {
  double maxR = 1.0;
  for (const Capsule& c : capsules) maxR = std::max(maxR, c.radius);
  // The cell size only changes the speed: every capsule is in each cell within its reach.
  cell_ = std::max(maxR + reach_, 1e-6);
  for (const Capsule& c : capsules) addCapsule(c);
}

void SweptBoundary::addCapsule(const Capsule& capsule) {
  capsules_.push_back(capsule);
  Segment& s = segments_.emplace_back();
  s.a = capsule.a;
  s.ab = sub(capsule.b, capsule.a);
  s.l2 = norm2(s.ab);
  s.radius = capsule.radius;
  bounds_.push_back(capsuleBound(capsule));
  insert(static_cast<std::uint32_t>(capsules_.size() - 1));
}

void SweptBoundary::truncate(std::size_t count) {
  if (count >= capsules_.size()) return;
  capsules_.resize(count);
  segments_.resize(count);
  bounds_.resize(count);
  grid_.clear();
  gridUsed_ = 0;
  for (std::uint32_t id = 0; id < capsules_.size(); ++id) insert(id);
}

void SweptBoundary::insert(std::uint32_t id) {
  const Capsule& c = capsules_[id];
  // Every capsule within reach + 2 reach of a point is in the point's cell (nearCapsules).
  const double pad = c.radius + 3.0 * reach_;
  long long lo[3], hi[3];
  for (int d = 0; d < 3; ++d) {
    lo[d] = floorIndex((std::min(c.a[d], c.b[d]) - pad) / cell_);
    hi[d] = floorIndex((std::max(c.a[d], c.b[d]) + pad) / cell_);
  }
  for (long long i = lo[0]; i <= hi[0]; ++i) {
    for (long long j = lo[1]; j <= hi[1]; ++j) {
      for (long long k = lo[2]; k <= hi[2]; ++k) {
        if (2 * (gridUsed_ + 1) > grid_.size()) {
          // Grow: every list moves to its slot in a table twice as large.
          std::vector<GridCell> old;
          old.swap(grid_);
          grid_.resize(std::max<std::size_t>(64, 2 * old.size()));
          for (GridCell& g : old) {
            if (!g.ids.empty()) grid_[slotOf(g.key)] = std::move(g);
          }
        }
        const long long kk = key(i, j, k);
        GridCell& g = grid_[slotOf(kk)];
        if (g.ids.empty()) {
          g.key = kk;
          ++gridUsed_;
        }
        g.ids.push_back(id);
      }
    }
  }
}

double SweptBoundary::segmentDistance(const Vec3& p, std::uint32_t id, Vec3& closest) const {
  const Segment& s = segments_[id];
  return segmentDistanceOf(p, s.a, s.ab, s.l2, closest);
}

// The scans' minimum: the first of equal signed distances (capsules offered in ascending order),
// with the offset of its closest axis point (its direction is formed once, by the caller).
struct SweptBoundary::FirstMinimum {
  double best = std::numeric_limits<double>::infinity();
  Nearest found;
  void offer(std::uint32_t id, double d, double n, const Vec3& p, const Vec3& q) {
    if (d < best) {
      best = d;
      found.id = id;
      found.v = sub(p, q);
      found.n = n;
    }
  }
  bool finish(double reach, double& sd, Nearest* nearest) const {
    if (!(best <= reach)) return false;
    sd = best;
    if (nearest) *nearest = found;
    return true;
  }
};

bool SweptBoundary::distanceAmong(const Vec3& p, std::span<const std::uint32_t> ids, double& sd,
                                  Nearest* nearest) const {
  if (ids.empty()) return false;
  // The plain scan (ascending, the first minimum on ties) over the capsules `skip` leaves. Only
  // the minimum's offset is kept: its direction (a division) is formed once, by the caller.
  const auto scan = [&](const auto& skip) {
    FirstMinimum m;
    for (const std::uint32_t id : ids) {
      if (skip(id)) continue;
      Vec3 q{};
      const double n = segmentDistance(p, id, q);
      m.offer(id, n - segments_[id].radius, n, p, q);
    }
    return m.finish(reach_, sd, nearest);
  };
  // A short list (a projection's near capsules): the plain scan itself is cheaper.
  if (ids.size() <= kPlainScanIds) return scan([](std::uint32_t /*id*/) { return false; });
  // Bit for bit the plain scan, fewer exact distances: the capsule with the nearest midpoint
  // gives an upper bound u of the minimum, and a capsule whose lower bound exceeds min(u, reach)
  // can neither be the minimum nor tie with it.
  std::uint32_t guess = ids[0];
  double guess2 = std::numeric_limits<double>::infinity();
  for (const std::uint32_t id : ids) {
    const auto& b = bounds_[id];
    const double dx = p[0] - b[0], dy = p[1] - b[1], dz = p[2] - b[2];
    const double m2 = dx * dx + dy * dy + dz * dz;
    if (m2 < guess2) {
      guess2 = m2;
      guess = id;
    }
  }
  Vec3 q0{};
  const double limit = std::min(segmentDistance(p, guess, q0) - segments_[guess].radius, reach_);
  return scan([&](std::uint32_t id) { return beyond(p, bounds_[id], limit); });
}

[[gnu::always_inline]] inline bool SweptBoundary::distanceBounded(const Vec3& x, double r,
                                                                  std::span<const NearCapsule> near,
                                                                  std::size_t seed, double& sd,
                                                                  Nearest* nearest) const {
  if (near.empty()) return false;
  // The signed distance of a capsule is 1-Lipschitz: d_C(x) >= d_C(p) - |x - p|. The seed's exact
  // value at x bounds the minimum from above, and a capsule whose lower bound exceeds it (with
  // a margin for rounding) is above the minimum: the plain scan over the rest picks the same
  // first minimum.
  Vec3 q0{};
  const double n0 = segmentDistance(x, near[seed].id, q0);
  const double d0 = n0 - segments_[near[seed].id].radius;
  const double skipAbove = d0 + r + kBoundTol;
  FirstMinimum m;
  for (std::size_t i = 0; i < near.size(); ++i) {
    const std::uint32_t id = near[i].id;
    Vec3 q = q0;
    double n = n0;
    if (i != seed) {
      if (near[i].distance > skipAbove) continue;
      n = segmentDistance(x, id, q);
    }
    m.offer(id, n - segments_[id].radius, n, x, q);
  }
  return m.finish(reach_, sd, nearest);
}

bool SweptBoundary::signedDistance(const Vec3& p, double& sd, Vec3* grad) const {
  // A cell lists its capsules in ascending order, and holds every capsule within reach of its
  // points: the minimum (the first one on ties) is the same whichever superset is scanned.
  const std::vector<std::uint32_t>* ids = cellOf(p);
  Nearest nearest;
  if (ids == nullptr || !distanceAmong(p, *ids, sd, grad ? &nearest : nullptr)) return false;
  if (grad) *grad = direction(nearest);
  return true;
}

bool SweptBoundary::nearCapsules(const Vec3& p, double extra, std::vector<std::uint32_t>& ids,
                                 double& sd) const {
  return nearCapsules(p, extra, ids, sd, nullptr);
}

bool SweptBoundary::nearCapsules(const Vec3& p, double extra, std::vector<std::uint32_t>& ids,
                                 double& sd, Vec3* grad) const {
  ids.clear();
  return nearCapsulesWith(p, extra, sd, grad,
                          [&](std::uint32_t id, double /*d*/) { ids.push_back(id); });
}

bool SweptBoundary::nearCapsules(const Vec3& p, double extra, std::vector<NearCapsule>& near,
                                 double& sd, Vec3* grad) const {
  near.clear();
  return nearCapsulesWith(p, extra, sd, grad, [&](std::uint32_t id, double d) {
    near.push_back({id, d});
  });
}

template <class List>
bool SweptBoundary::nearCapsulesWith(const Vec3& p, double extra, double& sd, Vec3* grad,
                                     const List& list) const {
  const std::vector<std::uint32_t>* cell = cellOf(p);
  if (cell == nullptr) return false;
  // d_C(x) >= d_C(p) - |x - p|: a capsule near some x within `extra` of p has d_C(p) <= reach +
  // extra (a margin for rounding).
  const double within = reach_ + extra + 1e-9;
  double best = std::numeric_limits<double>::infinity();
  Nearest found;
  for (const std::uint32_t id : *cell) {
    // A capsule beyond `within` is not listed, and only changes sd when sd > reach (false).
    if (beyond(p, bounds_[id], within)) continue;
    Vec3 q{};
    const double n = segmentDistance(p, id, q);
    const double d = n - segments_[id].radius;
    if (d < best) {
      // As distanceAmong: the first minimum (it is listed: d <= reach < within).
      best = d;
      found.id = id;
      found.v = sub(p, q);
      found.n = n;
    }
    if (d <= within) list(id, d);
  }
  if (!(best <= reach_)) return false;
  sd = best;
  if (grad) *grad = direction(found);
  return true;
}

bool SweptBoundary::project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
                            double* guard) const {
  return projectWith(p, basis, dims, maxMove, guard, [this](const Vec3& x, double& f, Nearest* g) {
    const std::vector<std::uint32_t>* ids = cellOf(x);
    return ids != nullptr && distanceAmong(x, *ids, f, g);
  });
}

bool SweptBoundary::project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
                            double* guard, std::span<const std::uint32_t> near) const {
  // Every point evaluated is within maxMove of p (see projectWith).
  return projectWith(
      p, basis, dims, maxMove, guard,
      [this, near](const Vec3& x, double& f, Nearest* g) { return distanceAmong(x, near, f, g); });
}

bool SweptBoundary::project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
                            double* guard, std::span<const std::uint32_t> near, double sdAtP,
                            const Vec3& gradAtP) const {
  const Eval0 first{sdAtP, gradAtP};
  return projectWith(
      p, basis, dims, maxMove, guard,
      [this, near](const Vec3& x, double& f, Nearest* g) { return distanceAmong(x, near, f, g); },
      &first);
}

bool SweptBoundary::project(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
                            double* guard, std::span<const NearCapsule> near, double sdAtP,
                            const Vec3& gradAtP) const {
  // p's nearest capsule (the first with its value) is the seed: near x it is usually the
  // nearest again, so its value skips the others.
  std::size_t seed = 0;
  while (seed + 1 < near.size() && !(near[seed].distance == sdAtP)) ++seed;
  const Eval0 first{sdAtP, gradAtP};
  const Vec3 start = p;
  return projectWith(
      p, basis, dims, maxMove, guard,
      [this, near, seed, &start](const Vec3& x, double& f, Nearest* g) {
        return distanceBounded(x, dist(x, start), near, seed, f, g);
      },
      &first);
}

template <class Eval>
bool SweptBoundary::projectWith(Vec3& p, const std::array<Vec3, 3>& basis, int dims, double maxMove,
                                double* guard, const Eval& signedDist, const Eval0* first) const {
  // guard: max over the evaluated points x of (f(x), or reach_ where none is near) + |x - p|
  // (see SmoothProjector::move). A capsule C changes the result only if d_C(x) <= f(x) at some
  // evaluated x, and d_C(x) >= d_C(p) - |x - p|. The Newton iterates approach the boundary, so f
  // falls as |x - p| grows: the sum stays near |sd(p)|, about half of max f + max |x - p|.
  double worst = -std::numeric_limits<double>::infinity();
  auto eval = [&](const Vec3& x, double& f, Nearest* g) {
    const bool near = signedDist(x, f, g);
    worst = std::max(worst, (near ? f : reach_) + dist(x, p));
    return near;
  };
  auto done = [&](bool ok) {
    if (guard) *guard = std::max(*guard, worst);
    return ok;
  };
  if (dims <= 0) return done(false);
  // A free vertex (the three axes, as freeBasis() gives them): the component of g in the space,
  // sum_k basis[k] (g . basis[k]), is g_i * 1 plus zeros in each coordinate, so exactly g_i + 0
  // (the sum of zeros is +0 whatever their signs). Formed so, it takes three dependent
  // products and sums off the chain every Newton step waits on.
  const bool axes = dims == 3 && isAxes(basis);
  Vec3 x = p;
  bool converged = false;
  for (int iter = 0; iter < 16; ++iter) {
    double f = 0.0;
    Vec3 g{};
    Nearest nearest;
    const bool known = iter == 0 && first != nullptr;
    if (known) {
      // The value at p, known (nearCapsules): what eval(p) gives, bit for bit.
      f = first->f;
      g = first->grad;
      worst = std::max(worst, f + dist(x, p));
    } else if (!eval(x, f, &nearest)) {
      return done(false);
    }
    if (std::abs(f) < 1e-10) {
      converged = true;  // evaluated at x just now: the check below would give the same
      break;
    }
    if (!known) g = direction(nearest);  // only now: a converged step never needs it
    Vec3 gt{0.0, 0.0, 0.0};
    if (axes) {
      gt = {g[0] + 0.0, g[1] + 0.0, g[2] + 0.0};
    } else {
      for (int k = 0; k < dims; ++k) gt = add(gt, scale(basis[k], dot(g, basis[k])));
    }
    const double gt2 = norm2(gt);
    if (gt2 < 1e-4) return done(false);  // the subspace grazes the boundary
    Vec3 step = scale(gt, -f / gt2);
    const double len = norm(step);
    if (len > maxMove) step = scale(step, maxMove / len);
    x = add(x, step);
    if (dist(x, p) > maxMove) return done(false);  // not evaluated: every x evaluated is within
  }
  double f = 0.0;
  if (!converged && (!eval(x, f, nullptr) || std::abs(f) > 1e-7)) return done(false);
  p = x;
  return done(true);
}

// ---- SmoothProjector ---------------------------------------------------------------------

namespace {

double longestLeafEdge(const HierarchicalMesh& mesh) {
  const TetMesh& m = mesh.rootMesh();
  double longest = 0.0;
  for (const auto& t : m.tets) {
    for (int i = 0; i < 4; ++i) {
      for (int j = i + 1; j < 4; ++j)
        longest = std::max(longest, dist(m.point(t[i]), m.point(t[j])));
    }
  }
  return longest / std::ldexp(1.0, mesh.params().dMax);
}

}  // namespace

SmoothProjector::SmoothProjector(const HierarchicalMesh& mesh, std::span<const Capsule> capsules,
                                 double band)
    : roots_(mesh.rootMesh()),
      swept_(capsules, band > 0 ? band : 1.5 * longestLeafEdge(mesh)),
      band_(band > 0 ? band : 1.5 * longestLeafEdge(mesh)) {
  const Adjacency& adj = mesh.adjacency();
  boundaryFace_.assign(roots_.numTets(), {0, 0, 0, 0});
  faceNormal_.assign(roots_.numTets() * 4, Vec3{0.0, 0.0, 0.0});
  const auto n = static_cast<std::uint64_t>(roots_.numPoints());
  vertexPlanes_.assign(roots_.numPoints(), PlaneSet{});
  edgePlanes_.reserve(3 * adj.boundary.size() / 2 + 1);  // each boundary edge in two faces
  for (const FaceRef& f : adj.boundary) {
    const auto& t = roots_.tets[f.tet];
    std::array<std::uint32_t, 3> v{};
    int k = 0;
    for (int j = 0; j < 4; ++j) {
      if (j != f.face) v[k++] = t[j];
    }
    Vec3 nrm = normalized(cross(sub(roots_.point(v[1]), roots_.point(v[0])),
                                sub(roots_.point(v[2]), roots_.point(v[0]))));
    if (dot(nrm, sub(roots_.point(t[f.face]), roots_.point(v[0]))) > 0) nrm = scale(nrm, -1.0);
    boundaryFace_[f.tet][f.face] = 1;
    faceNormal_[4 * std::size_t{f.tet} + f.face] = nrm;
    for (int a = 0; a < 3; ++a) {
      vertexPlanes_[v[a]].add(nrm);
      const std::uint32_t lo = std::min(v[a], v[(a + 1) % 3]);
      const std::uint32_t hi = std::max(v[a], v[(a + 1) % 3]);
      edgePlanes_[lo * n + hi].add(nrm);
    }
  }
}

std::array<double, 4> SmoothProjector::snapBary(std::uint32_t root, const Vec3& p) const {
  const auto& t = roots_.tets[root];
  const Vec3 a = roots_.point(t[0]);
  const Vec3 e1 = sub(roots_.point(t[1]), a);
  const Vec3 e2 = sub(roots_.point(t[2]), a);
  const Vec3 e3 = sub(roots_.point(t[3]), a);
  const Vec3 q = sub(p, a);
  const double det = dot(e1, cross(e2, e3));
  std::array<double, 4> w{};
  w[1] = dot(q, cross(e2, e3)) / det;
  w[2] = dot(e1, cross(q, e3)) / det;
  w[3] = dot(e1, cross(e2, q)) / det;
  w[0] = 1.0 - w[1] - w[2] - w[3];
  for (double& x : w) {
    if (std::abs(x) < kSnap) x = 0.0;
  }
  return w;
}

SurfaceConstraint SmoothProjector::constraintOf(std::uint32_t root,
                                                const std::array<double, 4>& bary) const {
  // Only which weights are 0 matters: the simplex of p in the root.
  unsigned simplex = 0;
  for (int j = 0; j < 4; ++j) {
    if (bary[j] != 0.0) simplex |= 1u << j;
  }
  return constraintOfSimplex(root, static_cast<std::uint8_t>(simplex));
}

SurfaceConstraint SmoothProjector::constraintOfSimplex(std::uint32_t root,
                                                       std::uint8_t simplex) const {
  // Bit j: weight j is not 0. Three: the face opposite the 0 weight; two: the edge's planes;
  // one: the vertex's planes.
  SurfaceConstraint c;
  const auto& t = roots_.tets[root];
  // The number of bits of the 4-bit mask, from a table in one word (std::popcount is a call
  // into libgcc without -mpopcnt).
  const int count = static_cast<int>((0x4332322132212110ull >> (4 * (simplex & 0xFu))) & 0xFu);
  if (count == 3) {
    const int f = std::countr_zero(static_cast<unsigned>(~simplex & 0xFu));  // the 0 weight
    if (boundaryFace_[root][f]) {
      c.planes = 1;
      c.normal[0] = faceNormal_[4 * std::size_t{root} + f];
    }
    return c;
  }
  const PlaneSet* planes = nullptr;
  if (count == 2) {
    const int j0 = std::countr_zero(static_cast<unsigned>(simplex));
    const int j1 = std::countr_zero(static_cast<unsigned>(simplex & (simplex - 1u)));
    const std::uint32_t lo = std::min(t[j0], t[j1]);
    const std::uint32_t hi = std::max(t[j0], t[j1]);
    const auto it = edgePlanes_.find(lo * static_cast<std::uint64_t>(roots_.numPoints()) + hi);
    if (it != edgePlanes_.end()) planes = &it->second;
  } else if (count == 1) {
    planes = &vertexPlanes_[t[std::countr_zero(static_cast<unsigned>(simplex))]];
  }
  if (!planes) return c;
  c.planes = planes->count;
  for (int k = 0; k < std::min(c.planes, 2); ++k) c.normal[k] = planes->n[k];
  return c;
}

double SmoothProjector::capsuleDistance(const Vec3& p, const Capsule& capsule) {
  Vec3 q{};
  return segmentDistance(p, capsule, q) - capsule.radius;
}

bool SmoothProjector::move(Vec3& p, const SurfaceConstraint& c, bool rimOutside,
                           double* guard) const {
  // The same steps as moveAsking(), with a fixed answer to the rim question.
  return moveAsking(
      p, c, [](const void* ctx) { return *static_cast<const bool*>(ctx); }, &rimOutside, guard);
}

bool SmoothProjector::moveAsking(Vec3& p, const SurfaceConstraint& c,
                                 bool (*rimOutside)(const void* ctx), const void* ctx,
                                 double* guard) const {
  std::array<Vec3, 3> basis{};
  const int dims = freeBasis(c, basis);
  if (dims == 0) {
    // Fixed whatever the capsules are.
    if (guard) *guard = -std::numeric_limits<double>::infinity();
    return false;
  }
  // Within the original surface the curve may lie far off where the cut grazes it: at most one
  // band there (no spikes along the rim).
  const double maxMove = dims == 3 ? 2.0 * band_ : band_;
  // The capsules that can be near any point the projection evaluates (all within maxMove of p),
  // found once: the iterations look at those only (the same result, bit for bit).
  thread_local std::vector<SweptBoundary::NearCapsule> near;
  double sd = 0.0;
  Vec3 grad{};
  const bool isNear = swept_.nearCapsules(p, maxMove, near, sd, &grad);
  // Decided by the value at p alone: only a capsule at least as close as that value changes it.
  if (guard) *guard = isNear ? sd : swept_.reach();
  if (!isNear || std::abs(sd) > band_) return false;
  // The rim question, only where the answer matters: an original-surface point outside the cut.
  if (c.planes > 0 && sd > 0 && !rimOutside(ctx)) return false;
  return swept_.project(p, basis, dims, maxMove, guard, near, sd, grad);
}

}  // namespace tetdrill::core
