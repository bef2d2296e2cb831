// SPDX-License-Identifier: AGPL-3.0-or-later
// bench_budget: the cost of erosion steps under an energy budget (material resistance, the
// device sessions' mode). A plunge as tetdrill-render-bench --device makes (from just outside the
// +x side, at mid height and depth, along -x), in steps of --step-mm, each given --energy J (what
// is left carries over, capped at 0.5 J like the simulator's maxStoredJ). Times every
// HierarchicalMesh::erode(burr, budget) call on this thread; prints JSON.
//
// Wall and thread CPU time (the CPU time is steadier on a loaded machine).
//   bench_budget [cube12|MESH.vtu] [--radius MM] [--dmax D] [--energy J] [--step-mm MM]
//                [--plunge-mm MM]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/percentile.h"
#include "tetdrill/core/tet_mesh.h"
#ifdef TETDRILL_BENCH_HAS_IO
#include "tetdrill/io/mesh_files.h"
#endif

namespace tc = tetdrill::core;

namespace {
double cpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

int main(int argc, char** argv) {
  std::string input = "cube12";
  double radius = 1.5, energy = 0.002, stepMm = 0.02, plungeMm = 6.0;
  int dMax = 5;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const bool more = i + 1 < argc;
    if (a == "--radius" && more) {
      radius = std::atof(argv[++i]);
    } else if (a == "--dmax" && more) {
      dMax = std::atoi(argv[++i]);
    } else if (a == "--energy" && more) {
      energy = std::atof(argv[++i]);
    } else if (a == "--step-mm" && more) {
      stepMm = std::atof(argv[++i]);
    } else if (a == "--plunge-mm" && more) {
      plungeMm = std::atof(argv[++i]);
    } else if (!a.empty() && a[0] != '-') {
      input = a;
    } else {
      std::fprintf(stderr, "bench_budget: unknown option %s\n", a.c_str());
      return 2;
    }
  }
  if (!(radius > 0 && energy > 0 && stepMm > 0 && plungeMm > 0 && dMax >= 0 && dMax <= 20)) {
    std::fprintf(stderr, "bench_budget: radius, energy, step and plunge must be > 0, dmax 0..20\n");
    return 2;
  }
  tc::TetMesh mesh;
  if (input == "cube12") {
    mesh = tc::makeCube12(10.0);
  } else {
#ifdef TETDRILL_BENCH_HAS_IO
    mesh = tetdrill::io::readTetMesh(input);
#else
    std::fprintf(stderr, "bench_budget: built without io: only cube12\n");
    return 2;
#endif
  }
  tc::ErosionParams params;
  params.dMax = dMax;
  tc::HierarchicalMesh hm(std::move(mesh), params);
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  const std::vector<double>& pts = hm.rootMesh().points;
  for (std::size_t i = 0; i + 2 < pts.size(); i += 3) {
    for (int j = 0; j < 3; ++j) {
      lo[j] = std::min(lo[j], pts[i + j]);
      hi[j] = std::max(hi[j], pts[i + j]);
    }
  }
  const tc::Vec3 start{hi[0] + radius + 0.5, 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  const double travel = radius + 0.5 + plungeMm;
  const int n = static_cast<int>(std::ceil(travel / stepMm));
  tc::ErosionBudget budget;
  std::vector<double> all, limited, plentiful, limitedCpu;
  double removed = 0.0, totalMs = 0.0, minCut = radius;
  tc::Vec3 at = start;
  for (int i = 1; i <= n; ++i) {
    const tc::Vec3 next{start[0] - travel * static_cast<double>(i) / n, start[1], start[2]};
    const tc::Capsule burr{at, next, radius};
    at = next;
    budget.energyJ = std::min(budget.energyJ + energy, 0.5);
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpuUs();
    const tc::StepResult r = hm.erode(burr, budget);
    const double cpu = cpuUs() - c0;
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
    totalMs += us / 1e3;
    removed += r.removedVolumeMm3;
    if (r.changedRoots.empty()) continue;  // not touching the mesh yet
    all.push_back(us);
    (r.budgetLimited ? limited : plentiful).push_back(us);
    if (r.budgetLimited) {
      minCut = std::min(minCut, r.cutRadiusMm);
      limitedCpu.push_back(cpu);
    }
  }
  using tc::percentile;
  std::printf(
      "{\"input\": \"%s\", \"radius_mm\": %.2f, \"dmax\": %d, \"energy_j\": %.4g, \"step_mm\": "
      "%.3f, "
      "\"plunge_mm\": %.1f, \"steps\": %d, \"cutting_steps\": %zu, \"limited_steps\": %zu, "
      "\"min_cut_radius_mm\": %.3f, \"removed_mm3\": %.3f, "
      "\"step_us_p50\": %.1f, \"step_us_p95\": %.1f, \"step_us_max\": %.1f, "
      "\"limited_step_us_p50\": %.1f, \"limited_step_us_p95\": %.1f, \"limited_step_us_max\": "
      "%.1f, "
      "\"limited_step_cpu_us_p50\": %.1f, \"limited_step_cpu_us_p95\": %.1f, \"total_ms\": %.1f, "
      "\"bbox_mm\": [%.1f, %.1f, %.1f, %.1f, %.1f, %.1f]}\n",
      input.c_str(), radius, dMax, energy, stepMm, plungeMm, n, all.size(), limited.size(), minCut,
      removed, percentile(all, 0.5), percentile(all, 0.95),
      all.empty() ? 0.0 : *std::max_element(all.begin(), all.end()), percentile(limited, 0.5),
      percentile(limited, 0.95),
      limited.empty() ? 0.0 : *std::max_element(limited.begin(), limited.end()),
      percentile(limitedCpu, 0.5), percentile(limitedCpu, 0.95), totalMs, lo[0], hi[0], lo[1],
      hi[1], lo[2], hi[2]);
  return 0;
}
