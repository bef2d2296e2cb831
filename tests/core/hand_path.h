// SPDX-License-Identifier: AGPL-3.0-or-later
// Hand-like random tool paths for the erosion equivalence tests (incremental walk, threads):
// straight strokes with small steps, reversals, zig-zags over their own cavity, stops and
// restarts, radius changes and jumps, drawn with a fixed seed.
#pragma once
#include <algorithm>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "oracle_geometry.h"
#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill {

using oracle::Vec3;

// A hand-like path of `count` capsules inside [lo - 1, hi + 1].
inline std::vector<core::Capsule> handPath(int count, const Vec3& lo, const Vec3& hi, double rMin,
                                           double rMax, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto randomPoint = [&]() {
    Vec3 p;
    for (int d = 0; d < 3; ++d) p[d] = lo[d] - 0.5 + u01(rng) * (hi[d] - lo[d] + 1.0);
    return p;
  };
  auto randomDir = [&]() {
    const Vec3 v{u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5};
    return oracle::scale(v, 1.0 / std::max(oracle::norm(v), 1e-9));
  };
  Vec3 pos = randomPoint();
  Vec3 dir = randomDir();
  double r = rMin + u01(rng) * (rMax - rMin);
  double stepLen = 0.02 + 0.15 * u01(rng);
  std::vector<core::Capsule> out;
  while (static_cast<int>(out.size()) < count) {
    const double e = u01(rng);
    if (e < 0.06) {
      dir = oracle::scale(dir, -1.0);  // reverse over the own cavity
    } else if (e < 0.12) {
      dir = randomDir();  // zig-zag
    } else if (e < 0.16) {
      // stop: the same sphere (or capsule) several times, then restart
      const int n = 1 + static_cast<int>(u01(rng) * 4);
      for (int k = 0; k < n; ++k) out.push_back({pos, pos, r});
      if (!out.empty() && out.size() >= 2 && u01(rng) < 0.5) out.push_back(out[out.size() - 2]);
    } else if (e < 0.21) {
      r = std::clamp(r * (0.7 + 0.6 * u01(rng)), rMin, rMax);  // radius change
    } else if (e < 0.24) {
      pos = randomPoint();  // jump: the tool is lifted and put down elsewhere
      out.push_back({pos, pos, r});
      continue;
    } else if (e < 0.30) {
      stepLen = 0.02 + 0.15 * u01(rng);
    } else if (e < 0.36) {
      // slight turn
      dir = oracle::scale(oracle::add(dir, oracle::scale(randomDir(), 0.2)), 1.0);
      dir = oracle::scale(dir, 1.0 / oracle::norm(dir));
    }
    Vec3 next = oracle::add(pos, oracle::scale(dir, stepLen));
    for (int d = 0; d < 3; ++d) {
      if (next[d] < lo[d] - 1.0 || next[d] > hi[d] + 1.0) {
        dir[d] = -dir[d];
        next = oracle::add(pos, oracle::scale(dir, stepLen));
      }
    }
    out.push_back({pos, next, r});
    pos = next;
  }
  out.resize(static_cast<std::size_t>(count));
  return out;
}

/// A mesh, a box for the paths, the engine's parameters and the burr radii of the paths.
struct PathCase {
  std::string name;
  core::TetMesh mesh;
  Vec3 lo, hi;
  core::ErosionParams params;
  double rMin, rMax;
};

/// The cases both equivalence tests run: a cube at d_max 4, a jittered Kuhn grid at 3, and a cube
/// at 5 with a minimum area (each test adds its own after these).
inline std::vector<PathCase> commonPathCases() {
  std::vector<PathCase> out;
  core::ErosionParams p;
  p.dMax = 4;
  out.push_back({"cube12_d4", core::makeCube12(10.0), {-5, -5, -5}, {5, 5, 5}, p, 0.6, 1.8});
  p.dMax = 3;
  out.push_back({"kuhn4_d3",
                 oracle::makeJitteredKuhnMesh(4, 4, 4, 2.5, {-5, -5, -5}, 0.2, 7),
                 {-5, -5, -5},
                 {5, 5, 5},
                 p,
                 0.5,
                 1.5});
  p.dMax = 5;
  p.aMin = 0.05;
  out.push_back({"cube12_d5_amin", core::makeCube12(10.0), {-5, -5, -5}, {5, 5, 5}, p, 0.5, 1.2});
  return out;
}

// The saved bytes of a hierarchy (HierarchicalMesh::save): two engines are in the same state
// iff these are equal.
inline std::string saved(const core::HierarchicalMesh& hm) {
  std::ostringstream os;
  hm.save(os);
  return os.str();
}

}  // namespace tetdrill
