// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/core/subdivision_scheme.h"

#include <algorithm>
#include <cstdlib>

namespace tetdrill::core::scheme {

namespace {

VertexPair norm(VertexPair p) { return p.a <= p.b ? p : VertexPair{p.b, p.a}; }

bool pairTouches(VertexPair p, int v) { return p.a == v || p.b == v; }

// Determinant sign of a child relative to the parent, from the reference tet (unit simplex).
int refSign(int c) {
  double x[4][3];
  const double ref[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int k = 0; k < 4; ++k) {
    const VertexPair p = kChildVertices[c][k];
    for (int j = 0; j < 3; ++j) x[k][j] = 0.5 * (ref[p.a][j] + ref[p.b][j]);
  }
  double u[3], v[3], w[3];
  for (int j = 0; j < 3; ++j) {
    u[j] = x[1][j] - x[0][j];
    v[j] = x[2][j] - x[0][j];
    w[j] = x[3][j] - x[0][j];
  }
  const double det = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                     u[2] * (v[0] * w[1] - v[1] * w[0]);
  return det > 0 ? 1 : -1;
}

Tables build() {
  Tables t;
  for (int c = 0; c < 8; ++c) {
    t.childSign[c] = refSign(c);
    for (int f = 0; f < 4; ++f) {
      ChildFace cf;
      // The face lies on parent face g iff none of its 3 points touches parent vertex g.
      for (int g = 0; g < 4; ++g) {
        bool on = true;
        for (int k = 0; k < 4; ++k) {
          if (k != f && pairTouches(kChildVertices[c][k], g)) on = false;
        }
        if (on) cf.parentFace = g;
      }
      if (cf.parentFace >= 0) {
        cf.sub = kCentre;
        for (int k = 0; k < 4; ++k) {
          const VertexPair p = kChildVertices[c][k];
          if (k != f && p.a == p.b) cf.sub = p.a;
        }
        t.childOnFace[cf.parentFace][cf.sub] = {static_cast<std::uint8_t>(c),
                                                static_cast<std::uint8_t>(f)};
      } else {
        // Find the sibling with the same 3 points.
        bool found = false;
        for (int c2 = 0; c2 < 8 && !found; ++c2) {
          if (c2 == c) continue;
          for (int f2 = 0; f2 < 4 && !found; ++f2) {
            std::array<std::uint8_t, 4> map{};
            int matched = 0;
            for (int k = 0; k < 4; ++k) {
              if (k == f) continue;
              for (int k2 = 0; k2 < 4; ++k2) {
                if (k2 != f2 && kChildVertices[c][k] == kChildVertices[c2][k2]) {
                  map[k] = static_cast<std::uint8_t>(k2);
                  ++matched;
                }
              }
            }
            if (matched == 3) {
              map[f] = static_cast<std::uint8_t>(f2);
              cf.sibling = static_cast<std::uint8_t>(c2);
              cf.siblingMap = map;
              found = true;
            }
          }
        }
        if (!found) std::abort();  // the scheme is wrong: cannot happen for red refinement
      }
      t.childFace[c][f] = cf;
    }
  }
  return t;
}

}  // namespace

const Tables& tables() {
  static const Tables kTables = build();
  return kTables;
}

CrossLink crossChild(const std::array<std::uint8_t, 4>& pvmap, int parentFace,
                     const std::array<VertexPair, 4>& ourPairs, int ourFace) {
  const Tables& t = tables();
  int s = kCentre;
  for (int k = 0; k < 4; ++k) {
    if (k != ourFace && ourPairs[k].a == ourPairs[k].b) s = ourPairs[k].a;
  }
  const int theirFace = pvmap[parentFace];
  const int theirSub = s == kCentre ? kCentre : pvmap[s];
  const ChildFaceRef ref = t.childOnFace[theirFace][theirSub];
  CrossLink link;
  link.child = ref.child;
  link.vmap[ourFace] = ref.face;
  const auto& theirPairs = kChildVertices[ref.child];
  for (int k = 0; k < 4; ++k) {
    if (k == ourFace) continue;
    const VertexPair mapped = norm({pvmap[ourPairs[k].a], pvmap[ourPairs[k].b]});
    for (int k2 = 0; k2 < 4; ++k2) {
      if (k2 != ref.face && theirPairs[k2] == mapped) link.vmap[k] = static_cast<std::uint8_t>(k2);
    }
  }
  return link;
}

namespace {

struct CrossTable {
  std::array<std::array<std::array<CrossLink, 4>, 8>, 256> link{};
};

CrossTable buildCross() {
  CrossTable t;
  std::array<std::uint8_t, 4> perm = {0, 1, 2, 3};
  do {
    const std::uint8_t code = vmapCode(perm);
    for (int c = 0; c < 8; ++c) {
      for (int f = 0; f < 4; ++f) {
        const int g = tables().childFace[c][f].parentFace;
        if (g >= 0) t.link[code][c][f] = crossChild(perm, g, kChildVertices[c], f);
      }
    }
  } while (std::next_permutation(perm.begin(), perm.end()));
  return t;
}

}  // namespace

const CrossLink& crossChildTabled(std::uint8_t pvmapCode, int c, int f) {
  static const CrossTable kCross = buildCross();
  return kCross.link[pvmapCode][c][f];
}

std::array<VertexPair, 4> subTrianglePairs(int f, int s) {
  std::array<VertexPair, 4> p{};
  for (int k = 0; k < 4; ++k) {
    if (k == f) continue;
    if (s != kCentre) {
      p[k] = norm({static_cast<std::uint8_t>(s), static_cast<std::uint8_t>(k)});
    } else {
      // Position k gets the midpoint of the edge opposite it within the face.
      std::uint8_t o[2];
      int n = 0;
      for (int j = 0; j < 4; ++j) {
        if (j != f && j != k) o[n++] = static_cast<std::uint8_t>(j);
      }
      p[k] = {o[0], o[1]};
    }
  }
  return p;
}

std::array<Lattice, 4> childLattice(const std::array<Lattice, 4>& parent, int child) {
  std::array<Lattice, 4> out{};
  for (int k = 0; k < 4; ++k) {
    const VertexPair p = kChildVertices[child][k];
    for (int j = 0; j < 4; ++j) out[k][j] = (parent[p.a][j] + parent[p.b][j]) / 2;
  }
  return out;
}

std::array<Lattice, 4> rootLattice() {
  std::array<Lattice, 4> r{};
  for (int k = 0; k < 4; ++k) r[k][k] = kLatticeOne;
  return r;
}

}  // namespace tetdrill::core::scheme
