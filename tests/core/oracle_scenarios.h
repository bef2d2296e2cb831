// SPDX-License-Identifier: AGPL-3.0-or-later
// Fixed-seed erosion scenarios shared by the oracle tests (issue 3, Correctness (a)-(e)):
// random tool paths on cube12 and on a random Delaunay-like (jittered Kuhn) mesh.
#pragma once
#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "oracle_geometry.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::oracle {

/// One fixed-seed case: a root mesh whose material is exactly the box [lo, hi], the engine
/// parameters and the capsules eroded in order.
struct Scenario {
  std::string name;
  core::TetMesh mesh;
  Vec3 lo{}, hi{};
  core::ErosionParams params;
  std::vector<core::Capsule> path;
};

/// Kept small so that the whole oracle suite runs in a few seconds (also under sanitizers).
inline std::vector<Scenario> oracleScenarios() {
  std::vector<Scenario> out;
  {
    Scenario s;
    s.name = "cube12_d4";
    s.mesh = core::makeCube12(10.0);
    s.lo = {-5, -5, -5};
    s.hi = {5, 5, 5};
    s.params.dMax = 4;
    s.path = randomCapsules(8, s.lo, s.hi, 1.0, 0.8, 2.5, 4.0, 1234);
    out.push_back(std::move(s));
  }
  {
    Scenario s;
    s.name = "cube12_d3_big";
    s.mesh = core::makeCube12(10.0);
    s.lo = {-5, -5, -5};
    s.hi = {5, 5, 5};
    s.params.dMax = 3;
    s.path = randomCapsules(6, s.lo, s.hi, 0.0, 2.0, 3.5, 6.0, 99);
    out.push_back(std::move(s));
  }
  {
    Scenario s;
    s.name = "cube12_d5_amin";
    s.mesh = core::makeCube12(10.0);
    s.lo = {-5, -5, -5};
    s.hi = {5, 5, 5};
    s.params.dMax = 5;
    s.params.aMin = 0.05;  // stops about one level above dMax on the larger cube12 tets
    s.path = randomCapsules(4, s.lo, s.hi, 0.5, 1.0, 2.0, 3.0, 4242);
    out.push_back(std::move(s));
  }
  {
    Scenario s;
    s.name = "kuhn4_d3";
    s.mesh = makeJitteredKuhnMesh(4, 4, 4, 2.5, {-5, -5, -5}, 0.2, 7);
    s.lo = {-5, -5, -5};
    s.hi = {5, 5, 5};
    s.params.dMax = 3;
    s.path = randomCapsules(8, s.lo, s.hi, 1.0, 0.8, 2.0, 4.0, 77);
    out.push_back(std::move(s));
  }
  {
    Scenario s;
    s.name = "kuhn3x2x2_d2_deep";
    s.mesh = makeJitteredKuhnMesh(3, 2, 2, 2.0, {0, 0, 0}, 0.25, 31);
    s.lo = {0, 0, 0};
    s.hi = {6, 4, 4};
    s.params.dMax = 2;
    s.path = randomCapsules(5, s.lo, s.hi, 0.5, 0.6, 1.5, 3.0, 313);
    out.push_back(std::move(s));
  }
  {
    // Root vertex orders shuffled: shared faces are seen through every vertex permutation.
    Scenario s;
    s.name = "kuhn3_shuffled_d3";
    s.mesh = makeJitteredKuhnMesh(3, 3, 3, 3.0, {-4.5, -4.5, -4.5}, 0.2, 8);
    std::mt19937_64 rng(88);
    for (auto& t : s.mesh.tets) std::shuffle(t.begin(), t.end(), rng);
    core::validateAndOrient(s.mesh, "shuffled Kuhn mesh");
    s.lo = {-4.5, -4.5, -4.5};
    s.hi = {4.5, 4.5, 4.5};
    s.params.dMax = 3;
    s.path = randomCapsules(7, s.lo, s.hi, 1.0, 0.8, 2.2, 4.0, 888);
    out.push_back(std::move(s));
  }
  return out;
}

/// Number of scenarios in oracleScenarios().
inline constexpr int kScenarioCount = 6;

/// Erodes the scenario's path; returns the sum of the steps' removed volumes.
inline double runScenario(const Scenario& s, core::HierarchicalMesh& hm) {
  double removed = 0.0;
  for (const auto& c : s.path) removed += hm.erode(c).removedVolumeMm3;
  return removed;
}

/// Largest root edge length (bounds every sub-tet diameter at depth d by 2 * this / 2^d).
inline double maxRootEdge(const core::TetMesh& m) {
  double e = 0.0;
  for (const auto& t : m.tets) {
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) e = std::max(e, norm(sub(m.point(t[i]), m.point(t[j]))));
  }
  return e;
}

}  // namespace tetdrill::oracle
