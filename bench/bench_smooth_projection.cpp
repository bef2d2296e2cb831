// SPDX-License-Identifier: AGPL-3.0-or-later
// bench_smooth_projection MESH.vtu|cube12 [RADIUS_MM] [STEPS] [REPEATS]: nanoseconds per smooth
// projection (SmoothProjector::move) of the corners a renderer projects on the stroke of
// tetdrill-render-bench (issue 16). The stroke is the same (+x side, mid height and depth, steps
// of 0.4 radius); after each step the capsule is recorded (when it changed the surface, as the
// renderer does) and the corners of the visible triangles in the changed render cells that no
// earlier step showed in the same root (the new cut wall, what the renderer's corner cache misses)
// are recorded with their constraint. Then the steps are replayed: per step the capsule is added
// and that step's corners are projected (with a guard, as the renderer's cache asks), timed in this
// thread's CPU time. The first step that changes the surface is left out (it projects every
// original-surface corner of its roots once, as the renderer's first update does). Prints one JSON
// line with the median over the repeats and a fingerprint of every result (position and guard bits)
// to compare two builds. Never fails on timing.
#include <time.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <unordered_set>
#include <vector>

#include "tetdrill/core/error.h"
#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/mix64.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/render/bone_scene.h"
#include "tetdrill/render/session.h"

namespace {

using namespace tetdrill;

struct Corner {
  core::Vec3 p{};
  core::SurfaceConstraint c{};
};

std::uint64_t bitsOf(double x) {
  std::uint64_t u = 0;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

using core::mix64;

double cpuNs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e9 * static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec);
}

// The distinct corners (per root: within a root a position is one lattice point) of the visible
// triangles a step re-extracts that no earlier step showed.
class NewCorners : public core::VisibleTriangleSink {
 public:
  NewCorners(const core::SmoothProjector& proj, std::vector<Corner>& out)
      : proj_(proj), out_(out) {}
  void add(const core::VisibleTriangle& t) override {
    for (int k = 0; k < 3; ++k) {
      const core::Vec3& p = t.corners[k];
      const std::uint64_t key = mix64(
          bitsOf(p[0]) ^ mix64(bitsOf(p[1]) ^ mix64(bitsOf(p[2]) ^ (std::uint64_t{t.root} << 1))));
      if (!seen_.insert(key).second) continue;
      // As the renderer: recomputed weights snapped to exact zeros.
      std::array<double, 4> b = t.bary[k];
      for (double& w : b) {
        if (std::abs(w) < 1e-9) w = 0.0;
      }
      out_.push_back({p, proj_.constraintOf(t.root, b)});
    }
  }

 private:
  const core::SmoothProjector& proj_;
  std::vector<Corner>& out_;
  std::unordered_set<std::uint64_t> seen_;  // 64-bit keys: a collision only skews the count
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_smooth_projection MESH.vtu|cube12 [RADIUS_MM] [STEPS] [REPEATS]\n";
    return 2;
  }
  try {
    const double r = argc > 2 ? std::atof(argv[2]) : 2.0;
    const int steps = argc > 3 ? std::atoi(argv[3]) : 80;
    const int repeats = argc > 4 ? std::max(1, std::atoi(argv[4])) : 5;
    render::SceneInput in = render::loadSceneInput(argv[1]);
    if (!in.mesh) throw InputError(std::string(argv[1]) + ": not a tet mesh");
    core::HierarchicalMesh mesh = std::move(*in.mesh);
    std::array<double, 6> b{};
    {
      // The render bench's stroke starts from the shown surface's bounds.
      render::BoneScene scene;
      scene.setMesh(mesh, 0);
      b = scene.bounds();
    }
    core::SmoothProjector proj(mesh, {});
    const double y = 0.5 * (b[2] + b[3]);
    const double z = 0.5 * (b[4] + b[5]);
    std::vector<core::Capsule> caps;
    std::vector<std::vector<Corner>> perStep;
    std::vector<Corner> scratch;
    NewCorners sink(proj, scratch);
    core::Vec3 prev{b[1] + r, y, z};
    for (int i = 1; i <= steps; ++i) {
      const core::Vec3 c{b[1] + r - 0.4 * r * i, y, z};
      const core::Capsule cap{prev, c, r};
      prev = c;
      const core::StepResult res = mesh.erode(cap);
      // As the renderer: a step that changes no root adds no capsule.
      if (res.changedRoots.empty()) continue;
      caps.push_back(cap);
      scratch.clear();
      for (std::size_t k = 0; k < res.changedRoots.size(); ++k)
        mesh.forEachVisibleTriangle(res.changedRoots[k], res.changedCells[k], sink);
      perStep.push_back(scratch);
    }
    std::size_t first = 0;
    while (first < perStep.size() && perStep[first].empty()) ++first;
    std::vector<double> nsPerCorner;
    std::vector<double> perStepCounts;
    std::uint64_t fingerprint = 0;
    std::size_t timedCorners = 0, movedCorners = 0;
    for (int rep = 0; rep < repeats; ++rep) {
      proj.truncateCapsules(0);
      double ns = 0.0;
      std::size_t n = 0, moved = 0;
      std::uint64_t sum = 0;
      for (std::size_t s = 0; s < perStep.size(); ++s) {
        proj.addCapsule(caps[s]);
        if (s <= first || perStep[s].empty()) continue;
        const double t0 = cpuNs();
        for (const Corner& k : perStep[s]) {
          core::Vec3 p = k.p;
          double guard = -1e300;
          moved += proj.move(p, k.c, false, &guard) ? 1 : 0;
          sum += mix64(bitsOf(p[0]) ^
                       mix64(bitsOf(p[1]) ^ mix64(bitsOf(p[2]) ^ mix64(bitsOf(guard)))));
        }
        ns += cpuNs() - t0;
        n += perStep[s].size();
        if (rep == 0) perStepCounts.push_back(static_cast<double>(perStep[s].size()));
      }
      nsPerCorner.push_back(n > 0 ? ns / static_cast<double>(n) : 0.0);
      fingerprint = sum;
      timedCorners = n;
      movedCorners = moved;
    }
    std::sort(nsPerCorner.begin(), nsPerCorner.end());
    std::printf(
        "{\"input\": \"%s\", \"burr_radius_mm\": %.2f, \"steps_timed\": %zu, \"corners\": %zu, "
        "\"corners_per_step_p50\": %.0f, \"moved\": %zu, \"repeats\": %d, "
        "\"ns_per_projection_median\": %.1f, \"ns_per_projection_min\": %.1f, "
        "\"fingerprint\": \"%016llx\"}\n",
        argv[1], r, perStepCounts.size(), timedCorners, core::percentile(perStepCounts, 0.5),
        movedCorners, repeats, core::percentile(nsPerCorner, 0.5), nsPerCorner.front(),
        static_cast<unsigned long long>(fingerprint));
    return 0;
  } catch (const InputError& e) {
    std::cerr << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "bench_smooth_projection: " << e.what() << "\n";
    return 1;
  }
}
