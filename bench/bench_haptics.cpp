// SPDX-License-Identifier: AGPL-3.0-or-later
// bench_haptics: runs the real three-thread simulator (haptic loop, collision + erosion, a
// consumer of the changed root tets) on the paper's cube while a scripted burr drills a spiral
// into it, at 1 kHz and at 4 kHz, on two meshes (cube12: 12 large roots, refined to dmax 5;
// grid10: 6000 roots of about 1 mm, dmax 2), and prints the loop statistics as JSON. It never fails
// on timing; the README quotes its numbers.
//
//   bench_haptics [SECONDS_PER_RATE] [RATE_HZ ...]     (defaults: 10 s, 1000 and 4000 Hz)
// TETDRILL_BENCH_SPIN_US sets the shortest spin before each deadline (default 100 us; it adapts
// upwards); TETDRILL_BENCH_NO_RT=1 keeps the haptic thread at normal priority.
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <numbers>
#include <string>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/haptics/device.h"
#include "tetdrill/haptics/simulator.h"

namespace {

using tetdrill::haptics::DeviceSample;

// A spiral descending from above the top face (z = 5) to z = 0 and back up, repeated: erosion
// happens throughout the run.
std::vector<DeviceSample> spiral(double seconds) {
  std::vector<DeviceSample> rows;
  const double dt = 0.01;
  for (double t = 0; t <= seconds + 1e-9; t += dt) {
    const double phase = std::fmod(t, 4.0) / 4.0;  // one dive every 4 s
    const double depth = phase < 0.5 ? phase * 2 : (1 - phase) * 2;
    DeviceSample s;
    s.t = t;
    const double a = 2.0 * std::numbers::pi * t / 1.5;
    const double r = 1.0 + 2.0 * phase;
    s.position = {r * std::cos(a), r * std::sin(a), 7.5 - 7.0 * depth};
    rows.push_back(s);
  }
  return rows;
}

// A 10 mm cube of n^3 cells, each split into 6 tets along its main diagonal (Kuhn), so the root
// tets are about as large as in a CT-derived bone mesh (1 mm for n = 10).
tetdrill::core::TetMesh gridCube(int n) {
  tetdrill::core::TetMesh m;
  const double h = 10.0 / n;
  const auto id = [n](int i, int j, int k) {
    return static_cast<std::uint32_t>((k * (n + 1) + j) * (n + 1) + i);
  };
  for (int k = 0; k <= n; ++k)
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        m.points.insert(m.points.end(), {-5.0 + i * h, -5.0 + j * h, -5.0 + k * h});
      }
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        for (const auto& p : perms) {
          int c[3] = {i, j, k};
          std::array<std::uint32_t, 4> t{};
          t[0] = id(c[0], c[1], c[2]);
          for (int s = 0; s < 3; ++s) {
            ++c[p[s]];
            t[s + 1] = id(c[0], c[1], c[2]);
          }
          m.tets.push_back(t);
        }
  m.density.assign(m.tets.size(), 1000.0f);
  return m;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 10.0;
  std::vector<double> rates;
  if (argc > 1) seconds = std::atof(argv[1]);
  for (int i = 2; i < argc; ++i) rates.push_back(std::atof(argv[i]));
  if (rates.empty()) rates = {1000.0, 4000.0};
  if (!(seconds > 0)) {
    std::cerr << "usage: bench_haptics [SECONDS_PER_RATE] [RATE_HZ ...]\n";
    return 2;
  }
  std::cout << "[\n";
  bool first = true;
  for (const std::string meshName : {"cube12", "grid10"})
    for (std::size_t k = 0; k < rates.size(); ++k) {
      tetdrill::core::TetMesh m =
          meshName == "cube12" ? tetdrill::core::makeCube12(10.0) : gridCube(10);
      tetdrill::core::validateAndOrient(m, meshName.c_str());
      const int dMax = meshName == "cube12" ? 5 : 2;
      tetdrill::haptics::ScriptedDevice dev(spiral(seconds), 3.0, "scripted:spiral");
      tetdrill::haptics::SimulatorConfig cfg;
      cfg.hapticHz = rates[k];
      cfg.durationS = seconds;
      cfg.tool.burrRadiusMm = 1.5;
      if (const char* spin = std::getenv("TETDRILL_BENCH_SPIN_US")) cfg.spinUs = std::atof(spin);
      if (std::getenv("TETDRILL_BENCH_NO_RT") != nullptr) cfg.realtimePriority = false;
      std::uint64_t consumed = 0;
      cfg.onChangedRoot = [&consumed](std::uint32_t) { ++consumed; };
      tetdrill::haptics::Simulator sim(
          tetdrill::core::HierarchicalMesh(std::move(m), tetdrill::core::ErosionParams{dMax}), dev,
          cfg);
      const tetdrill::haptics::SimulationStats s = sim.run();
      std::string json = tetdrill::haptics::statsToJson(s);
      while (!json.empty() && json.back() == '\n') json.pop_back();
      // Tag the run with its mesh: insert a first member into the object.
      json.insert(1, "\n  \"mesh\": \"" + meshName + "\", \"dmax\": " + std::to_string(dMax) + ",");
      std::cout << (first ? "" : ",\n") << json;
      first = false;
      std::cerr << "bench_haptics: " << meshName << " dmax " << dMax << ", " << rates[k]
                << " Hz: on time " << s.onTimeFraction * 100 << " %, period p99 " << s.periodUs.p99
                << " us, tick p99 " << s.tickUs.p99 << " us, collision " << s.collisionHz << " Hz, "
                << s.erosionEvents << " erosion events, " << s.removedVolumeMm3 << " mm^3\n";
    }
  std::cout << "\n]\n";
  return 0;
}
