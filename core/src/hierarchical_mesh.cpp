// SPDX-License-Identifier: AGPL-3.0-or-later
// The erosion engine (paper §2.1, §3.2). Layout:
//  - one pool of 32-bit node states for all hierarchies: pool[r] is root r, and the children of a
//    node are a block of 8 contiguous states pool[nRoots + 8b .. + 7];
//  - a node state is either "internal | block" or, for a leaf, 4 visible bits + an erased bit;
//  - node indices (root 0, children 8i+1..8i+8) are not stored: they follow from the path, and
//    every visit carries them (and the same-level neighbours, see NbRef) down from the root;
//  - the v_list (the paper's list of non-erased leaves) is implicit: the live leaves are found by
//    walking the instantiated part of each hierarchy, which costs no memory per node.
#include "tetdrill/core/hierarchical_mesh.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <istream>
#include <limits>
#include <ostream>
#include <string>
#include <unordered_map>

#include "tetdrill/core/error.h"
#include "tetdrill/core/subdivision_scheme.h"
#include "tetdrill/core/tree_table.h"

namespace tetdrill::core {

namespace {

using scheme::kMaxDepth;
using scheme::Lattice;

const scheme::Tables& kTab = scheme::tables();

constexpr std::uint32_t kInternal = 1u << 31;
constexpr std::uint32_t kErased = 1u << 4;
constexpr std::uint32_t kVisMask = 0xFu;
constexpr std::uint32_t kBlockMask = 0x3FFFFFFFu;
// On an internal node: some leaf below may have a visible face (a conservative hint, never
// cleared while the node is internal), so surface walks skip the hidden parts of a hierarchy.
constexpr std::uint32_t kMayShow = 1u << 30;

bool isInternal(std::uint32_t s) { return (s & kInternal) != 0; }
bool isErased(std::uint32_t s) { return !isInternal(s) && (s & kErased) != 0; }
bool isLiveLeaf(std::uint32_t s) { return !isInternal(s) && (s & kErased) == 0; }

// Volume of a depth-d node in units of rootVolume / 8^kMaxDepth (red refinement halves edges, so
// all 8 children have exactly 1/8 of the parent's volume).
std::uint64_t unitsAt(int depth) { return std::uint64_t{1} << (3 * (kMaxDepth - depth)); }
constexpr double kUnitScale = 1.0 / static_cast<double>(std::uint64_t{1} << 60);

// The same-level node across a face (maybe not instantiated: then its deepest instantiated
// ancestor covers it). vmap: our vertex slot -> its vertex slot for the 3 shared vertices;
// vmap[ourFace] = face (its face on the shared triangle).
struct NbRef {
  std::uint32_t root = kNoTet;  // kNoTet: mesh boundary
  std::uint8_t face = 0;
  std::array<std::uint8_t, 4> vmap{};
  std::uint64_t index = 0;
};

Vec3 mid(const Vec3& a, const Vec3& b) {
  return {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
}
Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

// The capsule with the quantities every distance query needs, computed once per step.
struct Tool {
  Vec3 a{};
  Vec3 b{};
  double radius = 0.0;
  Vec3 ab{};
  double invL2 = 0.0;  // 1 / |ab|^2, 0 for a sphere
  double r2 = 0.0;
  explicit Tool(const Capsule& c) : a(c.a), b(c.b), radius(c.radius), r2(c.radius * c.radius) {
    ab = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    invL2 = l2 > 0 ? 1.0 / l2 : 0.0;
  }
};

// Squared distance from p to the segment [a, b].
double segDist2(const Tool& c, const Vec3& p) {
  const Vec3 ap = {p[0] - c.a[0], p[1] - c.a[1], p[2] - c.a[2]};
  const double t = std::clamp(dot(ap, c.ab) * c.invL2, 0.0, 1.0);
  const Vec3 q = {ap[0] - t * c.ab[0], ap[1] - t * c.ab[1], ap[2] - t * c.ab[2]};
  return dot(q, q);
}

enum class Cls { kOutside, kInside, kCrossing };

// §3.2 classification against the capsule. Inside: all 4 vertices inside (the capsule is convex).
// Outside: proven by a bounding sphere or a separating face plane (conservative: never wrong,
// possibly "crossing" for a tet that just misses the tool).
Cls classifyNotInside(const Tool& c, const std::array<Vec3, 4>& p, bool precise = true);

Cls classify(const Tool& c, const std::array<Vec3, 4>& p) {
  const double r2 = c.r2;
  bool all = true;
  for (const Vec3& q : p) {
    if (segDist2(c, q) > r2) {
      all = false;
      break;
    }
  }
  if (all) return Cls::kInside;
  return classifyNotInside(c, p);
}

// Squared distance from p to the segment [a, b].
double pointSegDist2(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 ab = sub(b, a);
  const Vec3 ap = sub(p, a);
  const double l2 = dot(ab, ab);
  const double t = l2 > 0 ? std::clamp(dot(ap, ab) / l2, 0.0, 1.0) : 0.0;
  const Vec3 q = {ap[0] - t * ab[0], ap[1] - t * ab[1], ap[2] - t * ab[2]};
  return dot(q, q);
}

// Squared distance from p to the triangle (a, b, c): the plane distance when p projects inside,
// else the nearest edge.
double pointTriDist2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = cross(sub(b, a), sub(c, a));
  const double n2 = dot(n, n);
  if (n2 > 0) {
    const double h = dot(n, sub(p, a));
    const Vec3 q = {p[0] - h / n2 * n[0], p[1] - h / n2 * n[1], p[2] - h / n2 * n[2]};
    if (dot(n, cross(sub(b, a), sub(q, a))) >= 0 && dot(n, cross(sub(c, b), sub(q, b))) >= 0 &&
        dot(n, cross(sub(a, c), sub(q, c))) >= 0) {
      return h * h / n2;
    }
  }
  return std::min({pointSegDist2(p, a, b), pointSegDist2(p, b, c), pointSegDist2(p, c, a)});
}

// Squared distance between the segments [p0, p1] and [q0, q1]: the minimum of a convex function
// over [0,1]^2 is either the unconstrained minimum (when inside) or on the square's boundary,
// where one segment is reduced to an endpoint.
double segSegDist2(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  double best = std::min({pointSegDist2(p0, q0, q1), pointSegDist2(p1, q0, q1),
                          pointSegDist2(q0, p0, p1), pointSegDist2(q1, p0, p1)});
  const Vec3 d1 = sub(p1, p0);
  const Vec3 d2 = sub(q1, q0);
  const Vec3 r = sub(p0, q0);
  const double a = dot(d1, d1), b = dot(d1, d2), e = dot(d2, d2);
  const double cc = dot(d1, r), f = dot(d2, r);
  const double den = a * e - b * b;
  if (den > 1e-300 * a * e) {
    const double sP = (b * f - cc * e) / den;
    const double tQ = (a * f - b * cc) / den;
    if (sP > 0 && sP < 1 && tQ > 0 && tQ < 1) {
      const Vec3 x = {p0[0] + sP * d1[0] - q0[0] - tQ * d2[0],
                      p0[1] + sP * d1[1] - q0[1] - tQ * d2[1],
                      p0[2] + sP * d1[2] - q0[2] - tQ * d2[2]};
      best = std::min(best, dot(x, x));
    }
  }
  return best;
}

// Exact test "distance(capsule axis, tet) > radius": the axis misses the tet (clipped against
// the 4 face planes) and every feature pair is farther than the radius.
bool exactlyOutside(const Tool& c, const std::array<Vec3, 4>& p) {
  double t0 = 0.0, t1 = 1.0;
  bool misses = false;
  for (int f = 0; f < 4 && !misses; ++f) {
    const Vec3& q0 = p[scheme::faceSlotToVertex(f, 0)];
    Vec3 n = cross(sub(p[scheme::faceSlotToVertex(f, 1)], q0),
                   sub(p[scheme::faceSlotToVertex(f, 2)], q0));
    if (dot(n, sub(p[f], q0)) > 0) n = {-n[0], -n[1], -n[2]};
    const double num = dot(n, sub(c.a, q0));
    const double den = dot(n, c.ab);
    if (den == 0.0) {
      misses = num > 0;
    } else if (den > 0) {
      t1 = std::min(t1, -num / den);
    } else {
      t0 = std::max(t0, -num / den);
    }
    misses = misses || t0 > t1;
  }
  if (!misses) return false;
  double d2 = std::numeric_limits<double>::infinity();
  for (int f = 0; f < 4; ++f) {
    const Vec3& x = p[scheme::faceSlotToVertex(f, 0)];
    const Vec3& y = p[scheme::faceSlotToVertex(f, 1)];
    const Vec3& z = p[scheme::faceSlotToVertex(f, 2)];
    d2 = std::min({d2, pointTriDist2(c.a, x, y, z), pointTriDist2(c.b, x, y, z)});
    if (d2 <= c.r2) return false;  // the minimum can only go down: the answer is known
  }
  for (int e = 0; e < 6 && d2 > c.r2; ++e) {
    static constexpr int kE[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
    d2 = std::min(d2, segSegDist2(c.a, c.b, p[kE[e][0]], p[kE[e][1]]));
  }
  return d2 > c.r2;
}

// Outside or crossing, for a tet known to have a vertex outside the capsule.
// precise: also try the 4 face planes as separating planes, then the exact distance. Worth it
// for a leaf (a wrong
// "crossing" would refine it for nothing); for an internal node a wrong "crossing" only costs a
// visit of its children.
Cls classifyNotInside(const Tool& c, const std::array<Vec3, 4>& p, bool precise) {
  const Vec3 g = {0.25 * (p[0][0] + p[1][0] + p[2][0] + p[3][0]),
                  0.25 * (p[0][1] + p[1][1] + p[2][1] + p[3][1]),
                  0.25 * (p[0][2] + p[1][2] + p[2][2] + p[3][2])};
  double rr = 0.0;
  for (const Vec3& q : p) rr = std::max(rr, dot(sub(q, g), sub(q, g)));
  const double reach = c.radius + std::sqrt(rr);
  if (segDist2(c, g) > reach * reach) return Cls::kOutside;
  if (!precise) return Cls::kCrossing;
  // Separating plane normal to the direction from the nearest axis point to the centroid: 4 dot
  // products, and it settles most leaves just outside the tool. It answers only with a margin far
  // above rounding (1e-9 relative), where the exact test below is certain to say "outside" too, so
  // the classification is unchanged (bit-identical results), only cheaper.
  {
    const Vec3 ag = sub(g, c.a);
    const double t = std::clamp(dot(ag, c.ab) * c.invL2, 0.0, 1.0);
    const Vec3 u = {ag[0] - t * c.ab[0], ag[1] - t * c.ab[1], ag[2] - t * c.ab[2]};
    const double ul = std::sqrt(dot(u, u));
    if (ul > 0) {
      double minV = std::numeric_limits<double>::infinity();
      for (const Vec3& q : p) minV = std::min(minV, dot(sub(q, c.a), u));
      const double maxS = std::max(0.0, dot(c.ab, u));
      const double scale = 1.0 + c.radius + std::abs(c.a[0]) + std::abs(c.a[1]) + std::abs(c.a[2]) +
                           std::abs(g[0]) + std::abs(g[1]) + std::abs(g[2]);
      if ((minV - maxS) / ul > c.radius + 1e-9 * scale) return Cls::kOutside;
    }
  }
  for (int f = 0; f < 4; ++f) {
    const Vec3& o = p[f];
    const Vec3& q0 = p[scheme::faceSlotToVertex(f, 0)];
    Vec3 n = cross(sub(p[scheme::faceSlotToVertex(f, 1)], q0),
                   sub(p[scheme::faceSlotToVertex(f, 2)], q0));
    if (dot(n, sub(o, q0)) > 0) n = {-n[0], -n[1], -n[2]};
    const double len = std::sqrt(dot(n, n));
    if (!(len > 0)) continue;
    const double da = dot(n, sub(c.a, q0)) / len;
    const double db = dot(n, sub(c.b, q0)) / len;
    if (std::min(da, db) > c.radius) return Cls::kOutside;
  }
  return exactlyOutside(c, p) ? Cls::kOutside : Cls::kCrossing;
}

Vec3 centroid(const std::array<Vec3, 4>& p) {
  return {0.25 * (p[0][0] + p[1][0] + p[2][0] + p[3][0]),
          0.25 * (p[0][1] + p[1][1] + p[2][1] + p[3][1]),
          0.25 * (p[0][2] + p[1][2] + p[2][2] + p[3][2])};
}

// Edges of a tet in the order of the midpoints 4..9 of a node's 10 points, and each child
// vertex's point among them.
constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int pointOf(scheme::VertexPair v) {
  if (v.a == v.b) return v.a;
  for (int e = 0; e < 6; ++e) {
    if (kEdges[e][0] == v.a && kEdges[e][1] == v.b) return 4 + e;
  }
  return -1;
}
constexpr std::array<std::array<int, 4>, 8> makeChildPoints() {
  std::array<std::array<int, 4>, 8> t{};
  for (int c = 0; c < 8; ++c) {
    for (int k = 0; k < 4; ++k) t[c][k] = pointOf(scheme::kChildVertices[c][k]);
  }
  return t;
}
constexpr std::array<std::array<int, 4>, 8> kChildPoint = makeChildPoints();

// At the limit depth only "inside" matters (else the centroid decides): kCrossing stands for
// "not inside".
Cls classifyAtLimit(const Tool& c, const std::array<Vec3, 4>& p) {
  const double r2 = c.r2;
  for (const Vec3& q : p) {
    if (segDist2(c, q) > r2) return Cls::kCrossing;
  }
  return Cls::kInside;
}

double maxFaceArea(const std::array<Vec3, 4>& p) {
  double m = 0.0;
  for (int f = 0; f < 4; ++f) {
    const Vec3& q0 = p[scheme::faceSlotToVertex(f, 0)];
    const Vec3 n = cross(sub(p[scheme::faceSlotToVertex(f, 1)], q0),
                         sub(p[scheme::faceSlotToVertex(f, 2)], q0));
    m = std::max(m, 0.5 * std::sqrt(dot(n, n)));
  }
  return m;
}

// Canonical key of a lattice point: the global vertex ids with nonzero weight, sorted, and their
// weights (over 2^kMaxDepth). Every root sharing the point gives the same key.
struct PointKey {
  std::array<std::uint32_t, 4> id{kNoTet, kNoTet, kNoTet, kNoTet};
  std::array<std::uint32_t, 4> w{};
  bool operator==(const PointKey&) const = default;
};
struct PointKeyHash {
  std::size_t operator()(const PointKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (int i = 0; i < 4; ++i) {
      h = (h ^ k.id[i]) * 1099511628211ull;
      h = (h ^ k.w[i]) * 1099511628211ull;
    }
    // splitmix64 finaliser: good low bits for the power-of-two table.
    h ^= h >> 30;
    h *= 0xbf58476d1ce4e5b9ull;
    h ^= h >> 27;
    h *= 0x94d049bb133111ebull;
    h ^= h >> 31;
    return static_cast<std::size_t>(h);
  }
};

PointKey makeKey(const std::array<std::uint32_t, 4>& tet, const Lattice& l) {
  PointKey k;
  int n = 0;
  for (int i = 0; i < 4; ++i) {
    if (l[i] != 0) {
      k.id[n] = tet[i];
      k.w[n] = l[i];
      ++n;
    }
  }
  for (int i = 1; i < n; ++i) {
    for (int j = i; j > 0 && k.id[j - 1] > k.id[j]; --j) {
      std::swap(k.id[j - 1], k.id[j]);
      std::swap(k.w[j - 1], k.w[j]);
    }
  }
  return k;
}

// Merges points by canonical key; coordinates are computed in the key's order, so a point gets
// bit-identical coordinates from every root.
class PointMerger {
 public:
  PointMerger(const TetMesh& mesh, std::vector<double>& out) : mesh_(mesh), out_(out) {
    slots_.assign(1024, Entry{});
  }
  std::uint32_t get(const std::array<std::uint32_t, 4>& tet, const Lattice& l) {
    const PointKey k = makeKey(tet, l);
    // Open addressing with linear probing (no allocation per point).
    std::size_t mask = slots_.size() - 1;
    std::size_t i = PointKeyHash{}(k)&mask;
    while (slots_[i].value != kEmpty) {
      if (slots_[i].key == k) return slots_[i].value;
      i = (i + 1) & mask;
    }
    const auto id = static_cast<std::uint32_t>(out_.size() / 3);
    slots_[i] = {k, id};
    double x[3] = {0, 0, 0};
    for (int j = 0; j < 4 && k.id[j] != kNoTet; ++j) {
      const double w = static_cast<double>(k.w[j]) / static_cast<double>(scheme::kLatticeOne);
      for (int d = 0; d < 3; ++d) x[d] += w * mesh_.points[3 * std::size_t{k.id[j]} + d];
    }
    out_.insert(out_.end(), {x[0], x[1], x[2]});
    if (++count_ * 2 > slots_.size()) grow();
    return id;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  struct Entry {
    PointKey key;
    std::uint32_t value = kEmpty;
  };
  void grow() {
    std::vector<Entry> old(slots_.size() * 2, Entry{});
    old.swap(slots_);
    const std::size_t mask = slots_.size() - 1;
    for (const Entry& e : old) {
      if (e.value == kEmpty) continue;
      std::size_t i = PointKeyHash{}(e.key) & mask;
      while (slots_[i].value != kEmpty) i = (i + 1) & mask;
      slots_[i] = e;
    }
  }
  const TetMesh& mesh_;
  std::vector<double>& out_;
  std::vector<Entry> slots_;
  std::size_t count_ = 0;
};

Lattice latticeMid(const Lattice& a, const Lattice& b) {
  return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2, (a[3] + b[3]) / 2};
}

}  // namespace

struct HierarchicalMesh::Impl {
  TetMesh mesh;
  Adjacency adj;
  ErosionParams params;
  std::shared_ptr<const TreeTable> treeTable;
  // pool[r] (r < nRoots) is root r; block b is pool[nRoots + 8b .. + 7].
  std::vector<std::uint32_t> pool;
  std::vector<std::uint32_t> freeBlocks;
  std::vector<std::uint64_t> liveUnits;  // per root, in units of rootVolume / 8^kMaxDepth
  std::vector<double> rootVolume;
  double initialVolume = 0.0;

  // Uniform grid over the roots' bounding boxes, so a step only classifies the roots near the
  // tool (an acceleration structure like the Tree Table: not counted in stats().bytes).
  struct RootGrid {
    Vec3 lo{};
    double cell = 1.0;
    std::array<int, 3> dims{0, 0, 0};
    std::vector<std::uint32_t> start;  // per cell, CSR offsets into roots
    std::vector<std::uint32_t> roots;
  } grid;
  std::vector<std::uint32_t> stamp;  // per root: last query that listed it
  std::uint32_t stampNow = 0;

  // Per-step scratch.
  StepResult* step = nullptr;
  std::vector<std::uint32_t> changed;          // roots changed this step, each once
  std::vector<std::uint8_t> changedFlag;       // per root: listed in `changed`
  std::vector<std::uint64_t> changedCellBits;  // per root: render cells changed this step

  // Lists a changed root once: erasing a cavity pushes the same few roots thousands of times,
  // and sorting those duplicates cost more than the flags.
  void markChanged(std::uint32_t r) {
    if (changedFlag.size() != nRoots()) changedFlag.assign(nRoots(), 0);
    if (changedFlag[r]) return;
    changedFlag[r] = 1;
    changed.push_back(r);
  }
  // Marks root r changed in the render cells of `cells` (kRenderCellDepth).
  void markCells(std::uint32_t r, std::uint64_t cells) {
    markChanged(r);
    if (changedCellBits.size() != nRoots()) changedCellBits.assign(nRoots(), 0);
    changedCellBits[r] |= cells;
  }
  void clearChanged() {
    for (const std::uint32_t r : changed) {
      changedFlag[r] = 0;
      if (!changedCellBits.empty()) changedCellBits[r] = 0;
    }
    changed.clear();
  }
  // Moves the changed roots (sorted) and their cells into res; the lists are left empty.
  void takeChanged(StepResult& res) {
    std::sort(changed.begin(), changed.end());
    res.changedRoots = changed;
    res.changedCells.resize(changed.size());
    for (std::size_t i = 0; i < changed.size(); ++i) {
      res.changedCells[i] = changedCellBits.empty() ? kAllRenderCells : changedCellBits[changed[i]];
    }
    clearChanged();
  }
  // The render cells covered by the node with path `digits[0..depth)`: all of them for the
  // root, the 8 below a depth-1 node, else the one holding it.
  static std::uint64_t cellsOfPath(const std::uint8_t* digits, int depth) {
    static_assert(kRenderCellDepth == 2, "one bit per depth-2 node in a 64-bit mask");
    if (depth <= 0) return kAllRenderCells;
    if (depth == 1) return std::uint64_t{0xFF} << (8 * digits[0]);
    return std::uint64_t{1} << (8 * digits[0] + digits[1]);
  }
  // The same for node index idx at `depth` (known by every caller: no depth walk per erasure).
  static std::uint64_t cellsOfIndex(std::uint64_t idx, int depth) {
    int d = depth;
    while (d > kRenderCellDepth) {
      idx = scheme::parentIndex(idx);
      --d;
    }
    std::uint8_t digits[2] = {0, 0};
    for (int k = d - 1; k >= 0; --k) {
      digits[k] = static_cast<std::uint8_t>(scheme::childNumber(idx));
      idx = scheme::parentIndex(idx);
    }
    return cellsOfPath(digits, d);
  }
  std::vector<std::uint32_t> near;

  std::uint32_t nRoots() const { return static_cast<std::uint32_t>(mesh.tets.size()); }
  std::uint64_t blockBase(std::uint32_t state) const {
    return nRoots() + 8 * std::uint64_t{state & kBlockMask};
  }

  void init() {
    adj = buildAdjacency(mesh);
    const std::uint32_t n = nRoots();
    pool.assign(n, 0);
    liveUnits.assign(n, unitsAt(0));
    rootVolume.resize(n);
    initialVolume = 0.0;
    for (std::uint32_t r = 0; r < n; ++r) {
      const auto& t = mesh.tets[r];
      rootVolume[r] =
          signedVolume(mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3]));
      initialVolume += rootVolume[r];
      std::uint32_t vis = 0;
      for (int f = 0; f < 4; ++f) {
        if (adj.faces[r][f].tet == kNoTet) vis |= 1u << f;
      }
      pool[r] = vis;
    }
    buildGrid();
  }

  std::array<Vec3, 2> rootBox(std::uint32_t r) const {
    std::array<Vec3, 2> b = {mesh.point(mesh.tets[r][0]), mesh.point(mesh.tets[r][0])};
    for (int k = 1; k < 4; ++k) {
      const Vec3 p = mesh.point(mesh.tets[r][k]);
      for (int j = 0; j < 3; ++j) {
        b[0][j] = std::min(b[0][j], p[j]);
        b[1][j] = std::max(b[1][j], p[j]);
      }
    }
    return b;
  }

  void cellRange(const std::array<Vec3, 2>& box, std::array<int, 3>& c0,
                 std::array<int, 3>& c1) const {
    for (int j = 0; j < 3; ++j) {
      const double a = std::floor((box[0][j] - grid.lo[j]) / grid.cell);
      const double b = std::floor((box[1][j] - grid.lo[j]) / grid.cell);
      c0[j] = static_cast<int>(std::clamp(a, 0.0, static_cast<double>(grid.dims[j] - 1)));
      c1[j] = static_cast<int>(std::clamp(b, 0.0, static_cast<double>(grid.dims[j] - 1)));
    }
  }

  void buildGrid() {
    const std::uint32_t n = nRoots();
    std::array<Vec3, 2> all = rootBox(0);
    double meanEdge = 0.0;
    for (std::uint32_t r = 0; r < n; ++r) {
      const auto b = rootBox(r);
      for (int j = 0; j < 3; ++j) {
        all[0][j] = std::min(all[0][j], b[0][j]);
        all[1][j] = std::max(all[1][j], b[1][j]);
        meanEdge += (b[1][j] - b[0][j]) / 3.0;
      }
    }
    meanEdge /= n;
    grid.lo = all[0];
    double ext = 0.0;
    for (int j = 0; j < 3; ++j) ext = std::max(ext, all[1][j] - all[0][j]);
    // About one root box per cell, at most 128 cells a side.
    grid.cell = std::max(meanEdge, ext / 128.0);
    if (!(grid.cell > 0)) grid.cell = 1.0;
    for (int j = 0; j < 3; ++j) {
      grid.dims[j] =
          std::max(1, static_cast<int>(std::ceil((all[1][j] - all[0][j]) / grid.cell)) + 1);
    }
    const std::size_t cells = static_cast<std::size_t>(grid.dims[0]) * grid.dims[1] * grid.dims[2];
    std::vector<std::uint32_t> count(cells + 1, 0);
    auto forCells = [&](std::uint32_t r, auto&& fn) {
      std::array<int, 3> c0, c1;
      cellRange(rootBox(r), c0, c1);
      for (int z = c0[2]; z <= c1[2]; ++z) {
        for (int y = c0[1]; y <= c1[1]; ++y) {
          for (int x = c0[0]; x <= c1[0]; ++x) {
            fn((static_cast<std::size_t>(z) * grid.dims[1] + y) * grid.dims[0] + x);
          }
        }
      }
    };
    for (std::uint32_t r = 0; r < n; ++r) forCells(r, [&](std::size_t c) { ++count[c + 1]; });
    for (std::size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
    grid.start = count;
    grid.roots.resize(count[cells]);
    for (std::uint32_t r = 0; r < n; ++r)
      forCells(r, [&](std::size_t c) { grid.roots[count[c]++] = r; });
    stamp.assign(n, 0);
  }

  // Roots whose bounding box meets the tool's, ascending.
  void rootsNear(const Tool& tool, std::vector<std::uint32_t>& out) {
    out.clear();
    std::array<Vec3, 2> box;
    for (int j = 0; j < 3; ++j) {
      box[0][j] = std::min(tool.a[j], tool.b[j]) - tool.radius;
      box[1][j] = std::max(tool.a[j], tool.b[j]) + tool.radius;
    }
    if (++stampNow == 0) {
      std::fill(stamp.begin(), stamp.end(), 0);
      stampNow = 1;
    }
    std::array<int, 3> c0, c1;
    cellRange(box, c0, c1);
    for (int z = c0[2]; z <= c1[2]; ++z) {
      for (int y = c0[1]; y <= c1[1]; ++y) {
        for (int x = c0[0]; x <= c1[0]; ++x) {
          const std::size_t c = (static_cast<std::size_t>(z) * grid.dims[1] + y) * grid.dims[0] + x;
          for (std::uint32_t i = grid.start[c]; i < grid.start[c + 1]; ++i) {
            const std::uint32_t r = grid.roots[i];
            if (stamp[r] != stampNow) {
              stamp[r] = stampNow;
              out.push_back(r);
            }
          }
        }
      }
    }
    std::sort(out.begin(), out.end());
  }

  NbRef rootRef(std::uint32_t r, int g) const {
    const Adjacency::Entry& e = adj.faces[r][g];
    NbRef ref;
    if (e.tet == kNoTet) return ref;
    ref.root = e.tet;
    ref.face = e.face;
    ref.index = 0;
    for (int k = 0; k < 3; ++k) {
      ref.vmap[scheme::faceSlotToVertex(g, k)] =
          static_cast<std::uint8_t>(scheme::faceSlotToVertex(e.face, e.perm[k]));
    }
    ref.vmap[g] = e.face;
    return ref;
  }

  // Same-level neighbour of child c across its face f, from the parent's neighbours.
  static NbRef childRef(const std::array<NbRef, 4>& parentRefs, std::uint32_t ourRoot,
                        std::uint64_t parentIdx, int c, int f) {
    const scheme::ChildFace& cf = kTab.childFace[c][f];
    NbRef ref;
    if (cf.parentFace < 0) {
      ref.root = ourRoot;
      ref.index = scheme::childIndex(parentIdx, cf.sibling);
      ref.vmap = cf.siblingMap;
      ref.face = cf.siblingMap[f];
      return ref;
    }
    const NbRef& p = parentRefs[cf.parentFace];
    if (p.root == kNoTet) return ref;
    const scheme::CrossLink& link = scheme::crossChildTabled(scheme::vmapCode(p.vmap), c, f);
    ref.root = p.root;
    ref.index = scheme::childIndex(p.index, link.child);
    ref.vmap = link.vmap;
    ref.face = link.vmap[f];
    return ref;
  }

  // Walks root -> ref.index as far as instantiated. Returns the slot reached and its depth;
  // digits[k] is the child number taken below depth k.
  std::uint64_t resolve(const NbRef& ref, int& reached, int& depth,
                        std::array<std::uint8_t, kMaxDepth>& digits) const {
    depth = 0;
    std::uint64_t i = ref.index;
    std::array<std::uint8_t, kMaxDepth> rev{};
    while (i > 0) {
      rev[depth++] = static_cast<std::uint8_t>(scheme::childNumber(i));
      i = scheme::parentIndex(i);
    }
    for (int k = 0; k < depth; ++k) digits[k] = rev[depth - 1 - k];
    std::uint64_t slot = ref.root;
    for (int k = 0; k < depth; ++k) {
      const std::uint32_t s = pool[slot];
      if (!isInternal(s)) {
        reached = k;
        return slot;
      }
      slot = blockBase(s) + digits[k];
    }
    reached = depth;
    return slot;
  }

  // Live leaves on the face region (slot, face): kAny, true when some live leaf touches it;
  // otherwise, true when live leaves cover all of it.
  template <bool kAny>
  bool liveOnFaceRegion(std::uint64_t slot, int face) const {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) return (s & kErased) == 0;
    const std::uint64_t base = blockBase(s);
    const auto& cof = kTab.childOnFace[face];
    for (int q = 0; q < 5; ++q) {
      if (q == face) continue;
      if (liveOnFaceRegion<kAny>(base + cof[q].child, cof[q].face) == kAny) return kAny;
    }
    return !kAny;
  }
  bool liveOnFace(std::uint64_t slot, int face) const { return liveOnFaceRegion<true>(slot, face); }
  bool coveredSub(std::uint64_t slot, int face) const {
    return liveOnFaceRegion<false>(slot, face);
  }

  bool covered(const NbRef& ref) const {
    int reached = 0, depth = 0;
    std::array<std::uint8_t, kMaxDepth> digits{};
    const std::uint64_t slot = resolve(ref, reached, depth, digits);
    if (reached < depth) return (pool[slot] & kErased) == 0;
    return coveredSub(slot, ref.face);
  }

  // Sets the visible bit of the live leaves on the face region (slot, face); returns whether a
  // bit was new. `live` becomes true when the region has a live leaf at all.
  bool setVisibleSub(std::uint64_t slot, int face, bool& live) {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) {
      if (s & kErased) return false;
      live = true;
      if (s & (1u << face)) return false;
      pool[slot] = s | (1u << face);
      return true;
    }
    const std::uint64_t base = blockBase(s);
    const auto& cof = kTab.childOnFace[face];
    bool any = false;
    for (int q = 0; q < 5; ++q) {
      if (q == face) continue;
      any = setVisibleSub(base + cof[q].child, cof[q].face, live) || any;
    }
    if (any) pool[slot] |= kMayShow;
    return any;
  }

  // Erase rule (§2.1): the leaves of NTree(adj(t,i), j) become visible. `exposes`: material on
  // our side of the face was live until now, so the neighbour's exposed part grows even where
  // its visible bits were already set (a face partly exposed before): its render cells change.
  void markVisible(const NbRef& ref, bool exposes) {
    if (ref.root == kNoTet) return;
    int reached = 0, depth = 0;
    std::array<std::uint8_t, kMaxDepth> digits{};
    const std::uint64_t slot = resolve(ref, reached, depth, digits);
    bool any = false;
    bool grew = false;
    if (reached < depth) {
      // A coarser leaf covers the neighbour: find its face that contains ours.
      int face = ref.face;
      for (int k = depth - 1; k >= reached; --k) {
        face = kTab.childFace[digits[k]][face].parentFace;
      }
      const std::uint32_t s = pool[slot];
      if (face >= 0 && isLiveLeaf(s)) {
        if (!(s & (1u << face))) {
          pool[slot] = s | (1u << face);
          any = true;
        } else {
          grew = exposes;
        }
      }
    } else {
      bool live = false;
      any = setVisibleSub(slot, ref.face, live);
      grew = !any && exposes && live;
    }
    if (any || grew) markCells(ref.root, cellsOfPath(digits.data(), std::min(reached, depth)));
    if (any) {
      std::uint64_t p = ref.root;
      for (int k = 0; k < reached; ++k) {
        pool[p] |= kMayShow;
        p = blockBase(pool[p]) + digits[k];
      }
    }
  }

  std::uint64_t allocBlock() {
    if (!freeBlocks.empty()) {
      const std::uint32_t b = freeBlocks.back();
      freeBlocks.pop_back();
      return b;
    }
    const std::uint64_t b = (pool.size() - nRoots()) / 8;
    if (b > kBlockMask) throw ProcessingError("erosion: more than 2^30 node blocks");
    // Grow by 1/8 rather than doubling: bytes per node stays close to 4 (amortised O(1) still).
    if (pool.size() + 8 > pool.capacity()) pool.reserve(pool.capacity() + pool.capacity() / 8 + 64);
    pool.resize(pool.size() + 8, 0);
    return b;
  }

  // Refine rule (§2.1).
  void refine(std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
              const std::array<NbRef, 4>& refs) {
    const std::uint32_t vis = pool[slot] & kVisMask;
    const std::uint64_t b = allocBlock();
    const std::uint64_t base = nRoots() + 8 * b;
    const auto& tab = kTab;
    std::uint32_t mayShow = 0;
    for (int c = 0; c < 8; ++c) {
      std::uint32_t bits = 0;
      for (int f = 0; f < 4; ++f) {
        const int g = tab.childFace[c][f].parentFace;
        if (g < 0 || !(vis & (1u << g))) continue;
        if (refs[g].root == kNoTet) {
          bits |= 1u << f;
          continue;
        }
        if (!covered(childRef(refs, r, idx, c, f))) bits |= 1u << f;
      }
      pool[base + c] = bits;
      if (bits) mayShow = kMayShow;
    }
    pool[slot] = kInternal | mayShow | static_cast<std::uint32_t>(b);
    if (step) ++step->refinedNodes;
  }

  void eraseLeaf(std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
                 const std::array<NbRef, 4>& refs) {
    pool[slot] = kErased;
    liveUnits[r] -= unitsAt(depth);
    if (step) {
      step->removedVolumeMm3 += rootVolume[r] * static_cast<double>(unitsAt(depth)) * kUnitScale;
      ++step->erasedNodes;
    }
    markCells(r, cellsOfIndex(idx, depth));
    for (int f = 0; f < 4; ++f) markVisible(refs[f], true);
  }

  // Erases every live leaf below slot, frees the blocks; slot becomes an erased leaf.
  void eraseBelow(std::uint32_t r, std::uint64_t slot, int depth) {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) {
      if (!(s & kErased)) {
        liveUnits[r] -= unitsAt(depth);
        if (step) {
          step->removedVolumeMm3 +=
              rootVolume[r] * static_cast<double>(unitsAt(depth)) * kUnitScale;
          ++step->erasedNodes;
        }
      }
      pool[slot] = kErased;
      return;
    }
    const std::uint64_t base = blockBase(s);
    for (int c = 0; c < 8; ++c) eraseBelow(r, base + c, depth + 1);
    freeBlocks.push_back(s & kBlockMask);
    pool[slot] = kErased;
  }

  void eraseSubtree(std::uint32_t r, std::uint64_t slot, std::uint64_t idx, int depth,
                    const std::array<NbRef, 4>& refs) {
    bool exposes[4];
    for (int f = 0; f < 4; ++f) exposes[f] = liveOnFace(slot, f);
    eraseBelow(r, slot, depth);
    markCells(r, cellsOfIndex(idx, depth));
    for (int f = 0; f < 4; ++f) markVisible(refs[f], exposes[f]);
  }

  bool refinable(int depth, const std::array<Vec3, 4>& p) const {
    if (depth >= params.dMax) return false;
    return params.aMin <= 0.0 || maxFaceArea(p) >= params.aMin;
  }

  // Budget mode (ErosionBudget): erasures are collected and done afterwards, nearest first.
  struct Candidate {
    double dist2;
    std::uint32_t root;
    std::uint64_t index;
  };
  std::vector<Candidate>* collect = nullptr;

  void eraseOrCollect(const Tool& tool, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
                      int depth, const std::array<Vec3, 4>& p, const std::array<NbRef, 4>& refs) {
    if (collect) {
      collect->push_back({segDist2(tool, centroid(p)), r, idx});
    } else if (isInternal(pool[slot])) {
      eraseSubtree(r, slot, idx, depth, refs);
    } else {
      eraseLeaf(r, slot, idx, depth, refs);
    }
  }

  // Live volume below a slot, in units.
  std::uint64_t liveUnitsBelow(std::uint64_t slot, int depth) const {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) return (s & kErased) ? 0 : unitsAt(depth);
    std::uint64_t sum = 0;
    const std::uint64_t base = blockBase(s);
    for (int c = 0; c < 8; ++c) sum += liveUnitsBelow(base + c, depth + 1);
    return sum;
  }

  // Slot and same-level neighbours of node `index` of root r (the path computation); false when
  // the node is not instantiated.
  bool locate(std::uint32_t r, std::uint64_t index, std::uint64_t& slot, int& depth,
              std::array<NbRef, 4>& refs, bool useTable = true) const {
    std::array<std::uint8_t, kMaxDepth> digits{};
    depth = 0;
    for (std::uint64_t i = index; i > 0; i = scheme::parentIndex(i)) {
      digits[depth++] = static_cast<std::uint8_t>(scheme::childNumber(i));
    }
    std::reverse(digits.begin(), digits.begin() + depth);
    slot = r;
    for (int k = 0; k < depth; ++k) {
      const std::uint32_t s = pool[slot];
      if (!isInternal(s)) return false;
      slot = blockBase(s) + digits[k];
    }
    if (useTable && treeTable && depth <= treeTable->depth()) {
      // Tree Table (§2.1): neighbours inside the root by lookup; only faces on the root's
      // boundary follow the path into the neighbouring root.
      const TreeTable::Row row = treeTable->row(index);
      for (int f = 0; f < 4; ++f) {
        if (row.neighbour[f] != TreeTable::kOutsideRoot) {
          refs[f].root = r;
          refs[f].index = row.neighbour[f];
          refs[f].face = row.neighbourFace[f];
          refs[f].vmap = row.neighbourMap[f];
          continue;
        }
        // The faces of the ancestors containing face f, bottom up, then across the root face.
        std::array<std::uint8_t, kMaxDepth + 1> faces{};
        faces[depth] = static_cast<std::uint8_t>(f);
        for (int k = depth - 1; k >= 0; --k) {
          faces[k] = static_cast<std::uint8_t>(kTab.childFace[digits[k]][faces[k + 1]].parentFace);
        }
        NbRef ref = rootRef(r, faces[0]);
        for (int k = 0; k < depth && ref.root != kNoTet; ++k) {
          const scheme::CrossLink& link =
              scheme::crossChildTabled(scheme::vmapCode(ref.vmap), digits[k], faces[k + 1]);
          ref.index = scheme::childIndex(ref.index, link.child);
          ref.vmap = link.vmap;
          ref.face = link.vmap[faces[k + 1]];
        }
        refs[f] = ref;
      }
      return true;
    }
    refs = rootRefs(r);
    std::uint64_t idx = 0;
    for (int k = 0; k < depth; ++k) {
      std::array<NbRef, 4> cr;
      for (int f = 0; f < 4; ++f) cr[f] = childRef(refs, r, idx, digits[k], f);
      refs = cr;
      idx = scheme::childIndex(idx, digits[k]);
    }
    return true;
  }

  // Self-check: locate() through the Tree Table and through the path agree for the node.
  bool refsAgree(std::uint32_t r, std::uint64_t index) const {
    std::uint64_t s1 = 0, s2 = 0;
    int d1 = 0, d2 = 0;
    std::array<NbRef, 4> a, b;
    const bool ok1 = locate(r, index, s1, d1, a, true);
    const bool ok2 = locate(r, index, s2, d2, b, false);
    if (ok1 != ok2 || s1 != s2) return false;
    for (int f = 0; f < 4; ++f) {
      if (a[f].root != b[f].root) return false;
      if (a[f].root == kNoTet) continue;
      if (a[f].index != b[f].index || a[f].face != b[f].face || a[f].vmap != b[f].vmap)
        return false;
    }
    return true;
  }

  StepResult erodeWithBudget(const Capsule& tool, ErosionBudget& budget) {
    std::vector<Candidate> cands;
    collect = &cands;
    StepResult res = erode(tool);
    collect = nullptr;
    std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
      if (a.dist2 != b.dist2) return a.dist2 < b.dist2;
      if (a.root != b.root) return a.root < b.root;
      return a.index < b.index;
    });
    step = &res;
    clearChanged();
    for (std::size_t i = 0; i < res.changedRoots.size(); ++i) {
      markCells(res.changedRoots[i], res.changedCells[i]);
    }
    for (const Candidate& c : cands) {
      std::uint64_t slot = 0;
      int depth = 0;
      std::array<NbRef, 4> refs;
      if (!locate(c.root, c.index, slot, depth, refs)) continue;
      const std::uint64_t units = liveUnitsBelow(slot, depth);
      if (units == 0) continue;
      const double vol = rootVolume[c.root] * static_cast<double>(units) * kUnitScale;
      const double rho = mesh.density.empty() ? 1000.0 : static_cast<double>(mesh.density[c.root]);
      const double cost =
          vol * budget.specificEnergyJPerMm3 * std::max(rho, budget.minDensityHu) / 1000.0;
      if (cost > budget.energyJ) break;  // nearest first: the rest waits for more work
      budget.energyJ -= cost;
      if (isInternal(pool[slot])) {
        eraseSubtree(c.root, slot, c.index, depth, refs);
      } else {
        eraseLeaf(c.root, slot, c.index, depth, refs);
      }
    }
    step = nullptr;
    takeChanged(res);
    return res;
  }

  // §3.2 for one node already classified as not outside. `refs` are the node's same-level
  // neighbours, computed lazily from the parent's (most visited nodes never need them).
  struct LazyRefs {
    const std::array<NbRef, 4>* parent = nullptr;  // null: `own` is set (a root)
    std::uint64_t parentIdx = 0;
    int child = 0;
    std::array<NbRef, 4> own{};
  };
  const std::array<NbRef, 4>& refsOf(std::uint32_t r, LazyRefs& lr) const {
    if (lr.parent) {
      for (int k = 0; k < 4; ++k) lr.own[k] = childRef(*lr.parent, r, lr.parentIdx, lr.child, k);
      lr.parent = nullptr;
    }
    return lr.own;
  }

  void visit(const Tool& tool, Cls cls, std::uint32_t r, std::uint64_t slot, std::uint64_t idx,
             int depth, const std::array<Vec3, 4>& p, LazyRefs& lr) {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) {
      if (s & kErased) return;
      if (cls == Cls::kInside) {
        eraseOrCollect(tool, r, slot, idx, depth, p, refsOf(r, lr));
        return;
      }
      if (!refinable(depth, p)) {
        if (segDist2(tool, centroid(p)) <= tool.radius * tool.radius) {
          eraseOrCollect(tool, r, slot, idx, depth, p, refsOf(r, lr));
        }
        return;
      }
      refine(r, slot, idx, refsOf(r, lr));
      markCells(r, cellsOfIndex(idx, depth));
    } else if (cls == Cls::kInside) {
      eraseOrCollect(tool, r, slot, idx, depth, p, refsOf(r, lr));
      return;
    }
    const std::array<NbRef, 4>* myRefs = nullptr;
    const std::uint64_t base = blockBase(pool[slot]);
    // At the limit depth "outside" and "crossing" lead to the same centroid test, so the cheap
    // classification is enough there.
    const bool childAtLimit = depth + 1 >= params.dMax && params.aMin <= 0.0;
    // The 8 children share 10 points (4 vertices, 6 edge midpoints): test each point once.
    std::array<Vec3, 10> pts;
    std::array<bool, 10> in;
    for (int k = 0; k < 4; ++k) pts[k] = p[k];
    for (int e = 0; e < 6; ++e) pts[4 + e] = mid(p[kEdges[e][0]], p[kEdges[e][1]]);
    // Only the points of children with material left are tested (erased children are skipped).
    std::uint32_t needed = 0;
    for (int c = 0; c < 8; ++c) {
      if (isErased(pool[base + c])) continue;
      for (int k = 0; k < 4; ++k) needed |= 1u << kChildPoint[c][k];
    }
    for (int k = 0; k < 10; ++k) in[k] = (needed >> k & 1u) && segDist2(tool, pts[k]) <= tool.r2;
    bool allErased = true;
    for (int c = 0; c < 8; ++c) {
      if (isErased(pool[base + c])) continue;  // nothing left to erode there
      std::array<Vec3, 4> cp;
      bool allIn = true;
      for (int k = 0; k < 4; ++k) {
        const int q = kChildPoint[c][k];
        cp[k] = pts[q];
        allIn = allIn && in[q];
      }
      if (childAtLimit && !allIn && isLiveLeaf(pool[base + c]) &&
          segDist2(tool, centroid(cp)) > tool.r2) {
        allErased = false;
        continue;  // a limit leaf whose centroid is outside stays: no visit needed
      }
      const Cls ccls = allIn          ? Cls::kInside
                       : childAtLimit ? Cls::kCrossing
                                      : classifyNotInside(tool, cp, !isInternal(pool[base + c]));
      if (ccls != Cls::kOutside) {
        if (!myRefs) myRefs = &refsOf(r, lr);
        LazyRefs clr;
        clr.parent = myRefs;
        clr.parentIdx = idx;
        clr.child = c;
        visit(tool, ccls, r, base + c, scheme::childIndex(idx, c), depth + 1, cp, clr);
      }
      allErased = allErased && isErased(pool[base + c]);
    }
    if (allErased && !collect) {
      // Collapse a fully erased subtree: same region, less memory.
      freeBlocks.push_back(pool[slot] & kBlockMask);
      pool[slot] = kErased;
    } else if (!(pool[slot] & kMayShow)) {
      for (int c = 0; c < 8; ++c) {
        const std::uint32_t cs = pool[base + c];
        if (isInternal(cs) ? (cs & kMayShow) != 0 : isLiveLeaf(cs) && (cs & kVisMask) != 0) {
          pool[slot] |= kMayShow;
          break;
        }
      }
    }
  }

  std::array<Vec3, 4> rootPoints(std::uint32_t r) const {
    const auto& t = mesh.tets[r];
    return {mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3])};
  }
  std::array<NbRef, 4> rootRefs(std::uint32_t r) const {
    return {rootRef(r, 0), rootRef(r, 1), rootRef(r, 2), rootRef(r, 3)};
  }

  StepResult erode(const Capsule& capsule) {
    const Tool tool(capsule);
    StepResult res;
    step = &res;
    clearChanged();
    // A non-finite or empty tool erodes nothing (no exceptions in the haptic loop).
    bool finite = std::isfinite(tool.radius) && tool.radius > 0;
    for (int j = 0; j < 3; ++j)
      finite = finite && std::isfinite(tool.a[j]) && std::isfinite(tool.b[j]);
    if (finite) {
      rootsNear(tool, near);
      for (const std::uint32_t r : near) {
        const auto p = rootPoints(r);
        const Cls cls =
            params.dMax == 0 && params.aMin <= 0.0 ? classifyAtLimit(tool, p) : classify(tool, p);
        if (cls == Cls::kOutside) continue;
        LazyRefs lr;
        lr.own = rootRefs(r);
        visit(tool, cls, r, r, 0, 0, p, lr);
      }
    }
    step = nullptr;
    takeChanged(res);
    return res;
  }

  // ---- traversal for output ----------------------------------------------------------------
  struct LeafVisit {
    std::uint32_t root;
    std::uint64_t slot;
    std::uint64_t index;
    int depth;
    int sign;
    std::array<Lattice, 4> lat;
    std::array<NbRef, 4> refs;
  };

  // onlyShowing: skip subtrees without visible faces (the kMayShow hint).
  template <class Fn>
  void forEachLiveLeaf(std::uint32_t r, bool withRefs, Fn&& fn, bool onlyShowing = false) const {
    LeafVisit v{r, r, 0, 0, 1, scheme::rootLattice(), {}};
    if (withRefs) v.refs = rootRefs(r);
    walk(v, withRefs, fn, onlyShowing);
  }

  template <class Fn>
  void walk(const LeafVisit& v, bool withRefs, Fn& fn, bool onlyShowing) const {
    const std::uint32_t s = pool[v.slot];
    if (!isInternal(s)) {
      if (!(s & kErased)) fn(v);
      return;
    }
    if (onlyShowing && !(s & kMayShow)) return;
    const std::uint64_t base = blockBase(s);
    for (int c = 0; c < 8; ++c) {
      if (onlyShowing && !mayShowChild(pool[base + c])) continue;
      walk(childVisit(v, base, c, withRefs), withRefs, fn, onlyShowing);
    }
  }

  // Only live leaves with a visible face, and the internal nodes that may hold them, can show.
  static bool mayShowChild(std::uint32_t cs) {
    return isInternal(cs) ? (cs & kMayShow) != 0 : isLiveLeaf(cs) && (cs & kVisMask) != 0;
  }

  LeafVisit childVisit(const LeafVisit& v, std::uint64_t base, int c, bool withRefs) const {
    LeafVisit cv;
    cv.root = v.root;
    cv.slot = base + c;
    cv.index = scheme::childIndex(v.index, c);
    cv.depth = v.depth + 1;
    cv.sign = v.sign * kTab.childSign[c];
    cv.lat = scheme::childLattice(v.lat, c);
    if (withRefs) {
      for (int k = 0; k < 4; ++k) cv.refs[k] = childRef(v.refs, v.root, v.index, c, k);
    }
    return cv;
  }

  // The live leaves that may show, of the render cells in `cells` (kRenderCellDepth), with
  // their cell: the walk of appendVisible restricted to those cells.
  template <class Fn>
  void forEachShowingLeafInCells(std::uint32_t r, std::uint64_t cells, Fn&& fn) const {
    if (cells == 0) return;
    LeafVisit v0{r, r, 0, 0, 1, scheme::rootLattice(), rootRefs(r)};
    const std::uint32_t s = pool[r];
    if (!isInternal(s)) {
      if (!(s & kErased)) fn(v0, 0);
      return;
    }
    if (!(s & kMayShow)) return;
    const std::uint64_t base = blockBase(s);
    for (int c1 = 0; c1 < 8; ++c1) {
      const std::uint64_t byte = (cells >> (8 * c1)) & 0xFFu;
      if (byte == 0 || !mayShowChild(pool[base + c1])) continue;
      const LeafVisit v1 = childVisit(v0, base, c1, true);
      const std::uint32_t s1 = pool[v1.slot];
      if (!isInternal(s1)) {
        fn(v1, 8 * c1);  // a depth-1 leaf belongs to the first cell it covers
        continue;
      }
      const std::uint64_t base1 = blockBase(s1);
      for (int c2 = 0; c2 < 8; ++c2) {
        if (!((byte >> c2) & 1u) || !mayShowChild(pool[base1 + c2])) continue;
        const int cell = 8 * c1 + c2;
        auto inCell = [&](const LeafVisit& leaf) { fn(leaf, cell); };
        walk(childVisit(v1, base1, c2, true), true, inCell, true);
      }
    }
  }

  // Emits our face triangle `tri` (positions != f) oriented outward.
  template <class Emit>
  static void emitTri(int f, int sign, const std::array<Lattice, 4>& tri, Emit& emit,
                      bool onBoundary = false) {
    int k[3];
    int n = 0;
    for (int j = 0; j < 4; ++j) {
      if (j != f) k[n++] = j;
    }
    // For a positively oriented tet, faces 0 and 2 are outward in slot order, 1 and 3 reversed.
    const bool reverse = ((f & 1) != 0) != (sign < 0);
    if (reverse) std::swap(k[1], k[2]);
    emit(tri[k[0]], tri[k[1]], tri[k[2]], onBoundary);
  }

  // Exact surface (design note): recurse the face's quadtree along the other side's hierarchy and
  // emit the sub-triangles where the other side is erased.
  template <class Emit>
  void emitExposed(std::uint64_t theirSlot, const std::array<std::uint8_t, 4>& vmap, int f,
                   int sign, const std::array<Lattice, 4>& tri, Emit& emit) const {
    const std::uint32_t s = pool[theirSlot];
    if (!isInternal(s)) {
      if (s & kErased) emitTri(f, sign, tri, emit);
      return;
    }
    const std::uint64_t base = blockBase(s);
    for (int q = 0; q < 5; ++q) {
      if (q == f) continue;
      const auto pairs = scheme::subTrianglePairs(f, q);
      const scheme::CrossLink link = scheme::crossChild(vmap, f, pairs, f);
      std::array<Lattice, 4> sub{};
      for (int k = 0; k < 4; ++k) {
        if (k != f) sub[k] = latticeMid(tri[pairs[k].a], tri[pairs[k].b]);
      }
      emitExposed(base + link.child, link.vmap, f, sign, sub, emit);
    }
  }

  template <class Emit>
  void emitVisible(const LeafVisit& v, Emit& emit) const {
    const std::uint32_t s = pool[v.slot];
    for (int f = 0; f < 4; ++f) {
      if (!(s & (1u << f))) continue;
      const NbRef& ref = v.refs[f];
      if (ref.root == kNoTet) {
        emitTri(f, v.sign, v.lat, emit, true);
        continue;
      }
      int reached = 0, depth = 0;
      std::array<std::uint8_t, kMaxDepth> digits{};
      const std::uint64_t slot = resolve(ref, reached, depth, digits);
      if (reached < depth) {
        if (pool[slot] & kErased) emitTri(f, v.sign, v.lat, emit);
        continue;
      }
      emitExposed(slot, ref.vmap, f, v.sign, v.lat, emit);
    }
  }

  void appendVisible(std::uint32_t r, SurfaceMesh& out, PointMerger& merger) const {
    const auto& tet = mesh.tets[r];
    auto emit = [&](const Lattice& a, const Lattice& b, const Lattice& c, bool) {
      out.triangles.push_back({merger.get(tet, a), merger.get(tet, b), merger.get(tet, c)});
      out.rootId.push_back(r);
    };
    forEachLiveLeaf(
        r, true, [&](const LeafVisit& v) { emitVisible(v, emit); }, true);
  }

  void visibleInCells(std::uint32_t r, std::uint64_t cells, VisibleTriangleSink& sink) const {
    const std::array<Vec3, 4> p = rootPoints(r);
    VisibleTriangle vt;
    vt.root = r;
    auto emit = [&](const Lattice& a, const Lattice& b, const Lattice& c, bool onBoundary) {
      const Lattice* l[3] = {&a, &b, &c};
      for (int k = 0; k < 3; ++k) {
        Vec3 x{0.0, 0.0, 0.0};
        for (int j = 0; j < 4; ++j) {
          const double w =
              static_cast<double>((*l[k])[j]) / static_cast<double>(scheme::kLatticeOne);
          vt.bary[k][j] = w;
          for (int d = 0; d < 3; ++d) x[d] += w * p[j][d];
        }
        vt.corners[k] = x;
      }
      vt.onBoundary = onBoundary;
      sink.add(vt);
    };
    forEachShowingLeafInCells(r, cells, [&](const LeafVisit& v, int cell) {
      vt.cell = cell;
      emitVisible(v, emit);
    });
  }

  HierarchyStats stats() const {
    HierarchyStats st;
    st.nodes = pool.size() - 8 * freeBlocks.size();
    for (std::uint32_t r = 0; r < nRoots(); ++r) countLeaves(r, st);
    st.bytes = pool.capacity() * sizeof(std::uint32_t) +
               freeBlocks.capacity() * sizeof(std::uint32_t) +
               liveUnits.capacity() * sizeof(std::uint64_t);
    st.bytesPerNode =
        st.nodes ? static_cast<double>(st.bytes) / static_cast<double>(st.nodes) : 0.0;
    return st;
  }

  void countLeaves(std::uint64_t slot, HierarchyStats& st) const {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) {
      ++st.leaves;
      if (!(s & kErased)) {
        ++st.liveLeaves;
        st.visibleFaces += static_cast<std::uint64_t>(__builtin_popcount(s & kVisMask));
      }
      return;
    }
    const std::uint64_t base = blockBase(s);
    for (int c = 0; c < 8; ++c) countLeaves(base + c, st);
  }

  // ---- fragments (connected components of live leaves through shared faces) ----------------
  struct LeafRef {
    std::uint32_t root;
    std::uint64_t index;
    int depth;
  };

  // Calls fn(slot) for each live leaf of the face region (slot, face).
  template <class Fn>
  void forLiveOnFace(std::uint64_t slot, int face, Fn& fn) const {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) {
      if (!(s & kErased)) fn(slot);
      return;
    }
    const std::uint64_t base = blockBase(s);
    const auto& cof = kTab.childOnFace[face];
    for (int q = 0; q < 5; ++q) {
      if (q != face) forLiveOnFace(base + cof[q].child, cof[q].face, fn);
    }
  }

  FragmentReport fragments(double minVolume, StepResult* removed) {
    constexpr std::uint32_t kNone = 0xFFFFFFFFu;
    std::vector<std::uint32_t> leafOfSlot(pool.size(), kNone);
    std::vector<LeafRef> leaves;
    for (std::uint32_t r = 0; r < nRoots(); ++r) {
      forEachLiveLeaf(r, false, [&](const LeafVisit& v) {
        leafOfSlot[v.slot] = static_cast<std::uint32_t>(leaves.size());
        leaves.push_back({r, v.index, v.depth});
      });
    }
    std::vector<std::uint32_t> parent(leaves.size());
    for (std::uint32_t i = 0; i < parent.size(); ++i) parent[i] = i;
    auto find = [&](std::uint32_t x) {
      while (parent[x] != x) {
        parent[x] = parent[parent[x]];
        x = parent[x];
      }
      return x;
    };
    auto unite = [&](std::uint32_t a, std::uint32_t b) {
      a = find(a);
      b = find(b);
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    };
    for (std::uint32_t r = 0; r < nRoots(); ++r) {
      forEachLiveLeaf(r, true, [&](const LeafVisit& v) {
        const std::uint32_t me = leafOfSlot[v.slot];
        for (int f = 0; f < 4; ++f) {
          const NbRef& ref = v.refs[f];
          if (ref.root == kNoTet) continue;
          int reached = 0, depth = 0;
          std::array<std::uint8_t, kMaxDepth> digits{};
          const std::uint64_t slot = resolve(ref, reached, depth, digits);
          auto join = [&](std::uint64_t other) { unite(me, leafOfSlot[other]); };
          if (reached < depth) {
            if (isLiveLeaf(pool[slot])) join(slot);
          } else {
            forLiveOnFace(slot, ref.face, join);
          }
        }
      });
    }
    std::vector<double> vol(leaves.size(), 0.0);
    for (std::uint32_t i = 0; i < leaves.size(); ++i) {
      const LeafRef& l = leaves[i];
      vol[find(i)] += rootVolume[l.root] * static_cast<double>(unitsAt(l.depth)) * kUnitScale;
    }
    FragmentReport rep;
    std::vector<std::uint32_t> small;
    for (std::uint32_t i = 0; i < leaves.size(); ++i) {
      if (find(i) != i) continue;
      if (minVolume > 0 && vol[i] < minVolume) {
        small.push_back(i);
      } else {
        rep.volumesMm3.push_back(vol[i]);
      }
    }
    std::stable_sort(rep.volumesMm3.begin(), rep.volumesMm3.end(), std::greater<double>());
    StepResult res;
    if (!small.empty()) {
      std::vector<std::uint8_t> drop(leaves.size(), 0);
      for (std::uint32_t c : small) drop[c] = 1;
      step = &res;
      clearChanged();
      for (std::uint32_t i = 0; i < leaves.size(); ++i) {
        if (!drop[find(i)]) continue;
        std::uint64_t slot = 0;
        int depth = 0;
        std::array<NbRef, 4> refs;
        if (locate(leaves[i].root, leaves[i].index, slot, depth, refs) && isLiveLeaf(pool[slot])) {
          eraseLeaf(leaves[i].root, slot, leaves[i].index, depth, refs);
        }
      }
      step = nullptr;
      takeChanged(res);
    }
    if (removed) *removed = std::move(res);
    return rep;
  }

  bool hasVisible(std::uint64_t slot) const {
    const std::uint32_t s = pool[slot];
    if (!isInternal(s)) return isLiveLeaf(s) && (s & kVisMask) != 0;
    if (!(s & kMayShow)) return false;
    for (int c = 0; c < 8; ++c) {
      if (hasVisible(blockBase(s) + c)) return true;
    }
    return false;
  }

  double remaining() const {
    double sum = 0.0;
    for (std::uint32_t r = 0; r < nRoots(); ++r) {
      sum += rootVolume[r] * static_cast<double>(liveUnits[r]) * kUnitScale;
    }
    return sum;
  }
};

// ---- public API ------------------------------------------------------------------------------

HierarchicalMesh::HierarchicalMesh(TetMesh mesh, ErosionParams params)
    : impl_(std::make_unique<Impl>()) {
  if (params.dMax < 0 || params.dMax > kMaxDepth) {
    throw InputError("dmax: " + std::to_string(params.dMax) + " is out of range 0.." +
                     std::to_string(kMaxDepth));
  }
  if (!std::isfinite(params.aMin) || params.aMin < 0) {
    throw InputError("amin: must be a finite number >= 0");
  }
  if (params.treeTableDepth < 0 || params.treeTableDepth > 6) {
    throw InputError("tree table depth: " + std::to_string(params.treeTableDepth) +
                     " is out of range 0..6");
  }
  validateAndOrient(mesh);
  impl_->mesh = std::move(mesh);
  impl_->params = params;
  impl_->treeTable = TreeTable::shared(params.treeTableDepth);
  impl_->init();
}

HierarchicalMesh::HierarchicalMesh(const HierarchicalMesh& o)
    : impl_(std::make_unique<Impl>(*o.impl_)) {}
HierarchicalMesh& HierarchicalMesh::operator=(const HierarchicalMesh& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
HierarchicalMesh::HierarchicalMesh(HierarchicalMesh&&) noexcept = default;
HierarchicalMesh& HierarchicalMesh::operator=(HierarchicalMesh&&) noexcept = default;
HierarchicalMesh::~HierarchicalMesh() = default;

const TetMesh& HierarchicalMesh::rootMesh() const { return impl_->mesh; }
const Adjacency& HierarchicalMesh::adjacency() const { return impl_->adj; }
const ErosionParams& HierarchicalMesh::params() const { return impl_->params; }

StepResult HierarchicalMesh::erode(const Capsule& tool) { return impl_->erode(tool); }

StepResult HierarchicalMesh::erode(const Capsule& tool, ErosionBudget& budget) {
  return impl_->erodeWithBudget(tool, budget);
}

double HierarchicalMesh::initialVolumeMm3() const { return impl_->initialVolume; }
double HierarchicalMesh::remainingVolumeMm3() const { return impl_->remaining(); }
HierarchyStats HierarchicalMesh::stats() const { return impl_->stats(); }

bool HierarchicalMesh::isBorderRoot(std::uint32_t root) const { return impl_->hasVisible(root); }

void HierarchicalMesh::forEachVisibleTriangle(std::uint32_t root, std::uint64_t cells,
                                              VisibleTriangleSink& sink) const {
  if (root >= impl_->nRoots())
    throw InputError("forEachVisibleTriangle: no root " + std::to_string(root));
  impl_->visibleInCells(root, cells, sink);
}

void HierarchicalMesh::appendVisibleTriangles(std::uint32_t root, SurfaceMesh& out) const {
  PointMerger merger(impl_->mesh, out.points);
  impl_->appendVisible(root, out, merger);
}

SurfaceMesh HierarchicalMesh::visibleSurface() const {
  SurfaceMesh out;
  PointMerger merger(impl_->mesh, out.points);
  for (std::uint32_t r = 0; r < impl_->nRoots(); ++r) impl_->appendVisible(r, out, merger);
  return out;
}

SubTetMesh HierarchicalMesh::remainingSubTets() const {
  SubTetMesh out;
  PointMerger merger(impl_->mesh, out.points);
  const auto& m = impl_->mesh;
  for (std::uint32_t r = 0; r < impl_->nRoots(); ++r) {
    const auto& tet = m.tets[r];
    const float rho = m.density.empty() ? 0.0f : m.density[r];
    impl_->forEachLiveLeaf(r, false, [&](const Impl::LeafVisit& v) {
      std::array<std::uint32_t, 4> t{};
      for (int k = 0; k < 4; ++k) t[k] = merger.get(tet, v.lat[k]);
      if (v.sign < 0) std::swap(t[2], t[3]);
      out.tets.push_back(t);
      out.rootId.push_back(r);
      out.depth.push_back(static_cast<std::uint8_t>(v.depth));
      out.nodeIndex.push_back(v.index);
      out.density.push_back(rho);
    });
  }
  return out;
}

bool HierarchicalMesh::verifyTreeTable() const {
  bool ok = true;
  for (std::uint32_t r = 0; r < impl_->nRoots() && ok; ++r) {
    // Every instantiated node, leaves and internal nodes alike.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> stack = {{r, 0}};
    while (!stack.empty() && ok) {
      const auto [slot, index] = stack.back();
      stack.pop_back();
      ok = impl_->refsAgree(r, index);
      const std::uint32_t s = impl_->pool[slot];
      if (isInternal(s)) {
        for (int c = 0; c < 8; ++c)
          stack.push_back({impl_->blockBase(s) + c, scheme::childIndex(index, c)});
      }
    }
  }
  return ok;
}

FragmentReport HierarchicalMesh::fragments(double minVolumeMm3, StepResult* removed) {
  return impl_->fragments(minVolumeMm3, removed);
}

namespace {

// Session format (little-endian, the host's layout): magic "TDRLSESS", u32 version, i32 dMax,
// f64 aMin, i32 treeTableDepth, then arrays as u64 count + raw elements: points (f64), tets
// (4 x u32), density (f32), material (i32), node pool (u32 states), free blocks (u32). load()
// re-validates the mesh and the tree structure and recomputes the live volume counters.
constexpr char kMagic[8] = {'T', 'D', 'R', 'L', 'S', 'E', 'S', 'S'};
constexpr std::uint32_t kVersion = 1;

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void putVec(std::ostream& out, const std::vector<T>& v) {
  put<std::uint64_t>(out, v.size());
  if (!v.empty()) {
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
}

struct Reader {
  std::istream& in;
  std::string what;
  template <class T>
  T get() {
    T v{};
    if (!in.read(reinterpret_cast<char*>(&v), sizeof(T))) fail("truncated");
    return v;
  }
  template <class T>
  std::vector<T> getVec(std::uint64_t maxCount) {
    const auto n = get<std::uint64_t>();
    if (n > maxCount) fail("corrupt (array too long)");
    std::vector<T> v;
    // Read in chunks so that a corrupt length cannot allocate more than the stream holds.
    constexpr std::uint64_t kChunk = 1 << 20;
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(kChunk, n - done);
      v.resize(static_cast<std::size_t>(done + k));
      if (!in.read(reinterpret_cast<char*>(v.data() + done),
                   static_cast<std::streamsize>(k * sizeof(T)))) {
        fail("truncated");
      }
      done += k;
    }
    return v;
  }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(what + ": " + msg); }
};

}  // namespace

void HierarchicalMesh::save(std::ostream& out) const {
  const Impl& m = *impl_;
  out.write(kMagic, sizeof(kMagic));
  put(out, kVersion);
  put<std::int32_t>(out, m.params.dMax);
  put<double>(out, m.params.aMin);
  put<std::int32_t>(out, m.params.treeTableDepth);
  putVec(out, m.mesh.points);
  putVec(out, m.mesh.tets);
  putVec(out, m.mesh.density);
  putVec(out, m.mesh.material);
  putVec(out, m.pool);
  putVec(out, m.freeBlocks);
}

HierarchicalMesh HierarchicalMesh::load(std::istream& in, const char* what) {
  Reader rd{in, what ? what : "session"};
  char magic[8];
  if (!in.read(magic, sizeof(magic)) || std::memcmp(magic, kMagic, sizeof(magic)) != 0) {
    rd.fail("not a TetDrill session");
  }
  if (rd.get<std::uint32_t>() != kVersion) rd.fail("unsupported session version");
  ErosionParams params;
  params.dMax = rd.get<std::int32_t>();
  params.aMin = rd.get<double>();
  params.treeTableDepth = rd.get<std::int32_t>();
  constexpr std::uint64_t kMax = std::uint64_t{1} << 40;
  TetMesh mesh;
  mesh.points = rd.getVec<double>(kMax);
  mesh.tets = rd.getVec<std::array<std::uint32_t, 4>>(kMax);
  mesh.density = rd.getVec<float>(kMax);
  mesh.material = rd.getVec<std::int32_t>(kMax);
  std::vector<std::uint32_t> pool = rd.getVec<std::uint32_t>(kMax);
  std::vector<std::uint32_t> freeBlocks = rd.getVec<std::uint32_t>(kMax);
  HierarchicalMesh h = [&]() {
    try {
      return HierarchicalMesh(std::move(mesh), params);
    } catch (const InputError& e) {
      rd.fail(std::string("corrupt (") + e.what() + ")");
    }
  }();
  Impl& m = *h.impl_;
  const std::uint64_t n = m.nRoots();
  if (pool.size() < n || (pool.size() - n) % 8 != 0) rd.fail("corrupt (node pool size)");
  const std::uint64_t nBlocks = (pool.size() - n) / 8;
  // Every block is used exactly once: by one internal node or by the free list.
  std::vector<std::uint8_t> used(nBlocks, 0);
  for (std::uint32_t b : freeBlocks) {
    if (b >= nBlocks || used[b]) rd.fail("corrupt (free list)");
    used[b] = 1;
  }
  m.pool = std::move(pool);
  m.freeBlocks = std::move(freeBlocks);
  // Walk every hierarchy from its root (iteratively, depth bounded by dMax).
  struct Item {
    std::uint64_t slot;
    int depth;
  };
  std::vector<Item> stack;
  for (std::uint32_t r = 0; r < n; ++r) {
    std::uint64_t units = 0;
    stack.push_back({r, 0});
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const std::uint32_t s = m.pool[it.slot];
      if (!isInternal(s)) {
        if (s & ~(kVisMask | kErased)) rd.fail("corrupt (node state)");
        if (!(s & kErased)) units += unitsAt(it.depth);
        continue;
      }
      const std::uint32_t b = s & kBlockMask;
      if ((s & ~(kInternal | kMayShow | kBlockMask)) || b >= nBlocks || used[b] ||
          it.depth >= params.dMax) {
        rd.fail("corrupt (node tree)");
      }
      used[b] = 1;
      for (int c = 7; c >= 0; --c) stack.push_back({n + 8 * std::uint64_t{b} + c, it.depth + 1});
    }
    m.liveUnits[r] = units;
  }
  for (std::uint8_t u : used) {
    if (!u) rd.fail("corrupt (unreferenced nodes)");
  }
  return h;
}

}  // namespace tetdrill::core
