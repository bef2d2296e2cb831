// SPDX-License-Identifier: AGPL-3.0-or-later
// Root mesh: cube12, validation/orientation and face adjacency (paper §2).
#include "tetdrill/core/tet_mesh.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>

#include "tetdrill/core/error.h"
#include "tetdrill/core/vec3.h"

namespace tetdrill::core {

namespace {

// Sorted vertex triple of a face, packed for hashing.
struct FaceKey {
  std::array<std::uint32_t, 3> v;
  bool operator==(const FaceKey&) const = default;
};

struct FaceKeyHash {
  std::size_t operator()(const FaceKey& k) const {
    std::uint64_t h = 1469598103934665603ull;
    for (std::uint32_t x : k.v) {
      h ^= x;
      h *= 1099511628211ull;
    }
    return static_cast<std::size_t>(h);
  }
};

// Vertex slot of face slot k of face f (face f skips vertex f).
constexpr int faceSlotToVertex(int f, int k) { return k < f ? k : k + 1; }

FaceKey faceKey(const std::array<std::uint32_t, 4>& t, int f) {
  FaceKey k{{t[faceSlotToVertex(f, 0)], t[faceSlotToVertex(f, 1)], t[faceSlotToVertex(f, 2)]}};
  std::sort(k.v.begin(), k.v.end());
  return k;
}

}  // namespace

double signedVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) {
  const Vec3 u = sub(b, a);
  const Vec3 v = sub(c, a);
  const Vec3 w = sub(d, a);
  const double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                     u[2] * (v[0] * w[1] - v[1] * w[0]);
  return det / 6.0;
}

double totalVolume(const TetMesh& mesh) {
  double sum = 0.0;
  for (const auto& t : mesh.tets) {
    sum += std::abs(
        signedVolume(mesh.point(t[0]), mesh.point(t[1]), mesh.point(t[2]), mesh.point(t[3])));
  }
  return sum;
}

TetMesh makeCube12(double side) {
  TetMesh m;
  const double h = side / 2.0;
  // Corners 0..7 (bit 0: x, bit 1: y, bit 2: z), centre 8.
  for (int i = 0; i < 8; ++i) {
    m.points.push_back((i & 1) ? h : -h);
    m.points.push_back((i & 2) ? h : -h);
    m.points.push_back((i & 4) ? h : -h);
  }
  m.points.insert(m.points.end(), {0.0, 0.0, 0.0});
  // Each cube face as a quad (a,b,c,d) in cyclic order, split along a-c.
  const std::array<std::array<std::uint32_t, 4>, 6> quads = {
      {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
  for (const auto& q : quads) {
    m.tets.push_back({q[0], q[1], q[2], 8});
    m.tets.push_back({q[0], q[2], q[3], 8});
  }
  for (auto& t : m.tets) {
    if (signedVolume(m.point(t[0]), m.point(t[1]), m.point(t[2]), m.point(t[3])) < 0) {
      std::swap(t[0], t[1]);
    }
  }
  m.density.assign(m.tets.size(), 1000.0f);
  m.material.assign(m.tets.size(), 0);
  return m;
}

void validateAndOrient(TetMesh& mesh, const char* what) {
  const std::string src = what ? what : "mesh";
  auto fail = [&](const std::string& msg) { throw InputError(src + ": " + msg); };
  if (mesh.points.size() % 3 != 0) fail("point array length is not a multiple of 3");
  if (mesh.tets.empty()) fail("no tetrahedra");
  if (mesh.numPoints() >= kNoTet) fail("too many points");
  if (mesh.tets.size() >= kNoTet) fail("too many tetrahedra");
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    if (!std::isfinite(mesh.points[i])) {
      fail("point " + std::to_string(i / 3) + " has a non-finite coordinate");
    }
  }
  if (!mesh.density.empty() && mesh.density.size() != mesh.tets.size()) {
    fail("density has " + std::to_string(mesh.density.size()) + " values for " +
         std::to_string(mesh.tets.size()) + " tetrahedra");
  }
  for (std::size_t i = 0; i < mesh.density.size(); ++i) {
    if (!std::isfinite(mesh.density[i]))
      fail("tet " + std::to_string(i) + " has a non-finite density");
  }
  if (!mesh.material.empty() && mesh.material.size() != mesh.tets.size()) {
    fail("material has " + std::to_string(mesh.material.size()) + " values for " +
         std::to_string(mesh.tets.size()) + " tetrahedra");
  }
  const std::size_t np = mesh.numPoints();
  for (std::size_t ti = 0; ti < mesh.tets.size(); ++ti) {
    auto& t = mesh.tets[ti];
    for (int k = 0; k < 4; ++k) {
      if (t[k] >= np) {
        fail("tet " + std::to_string(ti) + " has vertex id " + std::to_string(t[k]) +
             " out of range (" + std::to_string(np) + " points)");
      }
      for (int j = 0; j < k; ++j) {
        if (t[j] == t[k]) fail("tet " + std::to_string(ti) + " is degenerate (repeated vertex)");
      }
    }
    const Vec3 p0 = mesh.point(t[0]);
    const Vec3 p1 = mesh.point(t[1]);
    const Vec3 p2 = mesh.point(t[2]);
    const Vec3 p3 = mesh.point(t[3]);
    double l2 = 0.0;
    const std::array<Vec3, 4> p = {p0, p1, p2, p3};
    for (int a = 0; a < 4; ++a) {
      for (int b = a + 1; b < 4; ++b) l2 = std::max(l2, norm2(sub(p[a], p[b])));
    }
    const double vol = signedVolume(p0, p1, p2, p3);
    // Relative threshold: a tet flatter than 1e-12 of its size is numerically unusable.
    if (!(std::abs(vol) > 1e-12 * l2 * std::sqrt(l2))) {
      fail("tet " + std::to_string(ti) + " is degenerate (zero volume)");
    }
    if (vol < 0) std::swap(t[0], t[1]);
  }
  // Manifoldness: every face is shared by at most two tets, which lie on opposite sides.
  std::unordered_map<FaceKey, std::uint32_t, FaceKeyHash> first;
  std::unordered_map<FaceKey, int, FaceKeyHash> count;
  first.reserve(mesh.tets.size() * 4);
  for (std::uint32_t ti = 0; ti < mesh.tets.size(); ++ti) {
    for (int f = 0; f < 4; ++f) {
      const FaceKey k = faceKey(mesh.tets[ti], f);
      auto [it, inserted] = first.emplace(k, ti);
      int& c = count[k];
      ++c;
      if (c > 2) {
        fail("non-manifold: face (" + std::to_string(k.v[0]) + "," + std::to_string(k.v[1]) + "," +
             std::to_string(k.v[2]) + ") is shared by more than two tets");
      }
      if (!inserted) {
        // Both positively oriented: the opposite vertices must lie on opposite sides.
        const auto& a = mesh.tets[it->second];
        int fa = 0;
        while (fa < 4 && !(faceKey(a, fa) == k)) ++fa;
        const auto& b = mesh.tets[ti];
        const Vec3 q0 = mesh.point(k.v[0]);
        const Vec3 q1 = mesh.point(k.v[1]);
        const Vec3 q2 = mesh.point(k.v[2]);
        const double sa = signedVolume(q0, q1, q2, mesh.point(a[fa]));
        const double sb = signedVolume(q0, q1, q2, mesh.point(b[f]));
        if ((sa > 0) == (sb > 0)) {
          fail("tets " + std::to_string(it->second) + " and " + std::to_string(ti) +
               " overlap (same side of a shared face)");
        }
      }
    }
  }
}

Adjacency buildAdjacency(const TetMesh& mesh) {
  Adjacency adj;
  adj.faces.assign(mesh.tets.size(), {});
  std::unordered_map<FaceKey, FaceRef, FaceKeyHash> open;
  open.reserve(mesh.tets.size() * 2);
  for (std::uint32_t ti = 0; ti < mesh.tets.size(); ++ti) {
    for (std::uint8_t f = 0; f < 4; ++f) {
      const FaceKey k = faceKey(mesh.tets[ti], f);
      auto it = open.find(k);
      if (it == open.end()) {
        open.emplace(k, FaceRef{ti, f});
        continue;
      }
      const FaceRef o = it->second;
      open.erase(it);
      const auto& a = mesh.tets[ti];
      const auto& b = mesh.tets[o.tet];
      auto& ea = adj.faces[ti][f];
      auto& eb = adj.faces[o.tet][o.face];
      ea.tet = o.tet;
      ea.face = o.face;
      eb.tet = ti;
      eb.face = f;
      for (int ka = 0; ka < 3; ++ka) {
        for (int kb = 0; kb < 3; ++kb) {
          if (a[faceSlotToVertex(f, ka)] == b[faceSlotToVertex(o.face, kb)]) {
            ea.perm[ka] = static_cast<std::uint8_t>(kb);
            eb.perm[kb] = static_cast<std::uint8_t>(ka);
          }
        }
      }
    }
  }
  // Boundary faces in (tet, face) order, so the list is deterministic.
  for (std::uint32_t ti = 0; ti < mesh.tets.size(); ++ti) {
    for (std::uint8_t f = 0; f < 4; ++f) {
      if (adj.faces[ti][f].tet == kNoTet) adj.boundary.push_back({ti, f});
    }
  }
  return adj;
}

}  // namespace tetdrill::core
