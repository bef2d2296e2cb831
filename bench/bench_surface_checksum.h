// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-render-bench --checksum: a fingerprint of the surface a BoneScene shows, so that two
// builds of an optimisation can be compared bit for bit on the benchmark's own runs; and
// --scratch-diff: how far the incremental surface is from one built from scratch.
#pragma once
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <vector>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/core/mix64.h"
#include "tetdrill/render/bone_scene.h"

#include <vtkActor.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkMapper.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkProp.h>

namespace tetdrill::bench {

/// Calls f(pos, nrm) for every shown triangle: its 9 position and 9 normal floats as the mapper
/// gets them (nrm all zero when the chunk has no normals).
template <class F>
void forEachShownTriangle(const render::BoneScene& scene, const F& f) {
  for (vtkProp* prop : scene.surfaceProps()) {
    auto* actor = vtkActor::SafeDownCast(prop);
    if (actor == nullptr || actor->GetMapper() == nullptr) continue;
    auto* pd = vtkPolyData::SafeDownCast(actor->GetMapper()->GetInputDataObject(0, 0));
    if (pd == nullptr || pd->GetNumberOfPolys() == 0 || pd->GetPoints() == nullptr) continue;
    auto* pos = vtkFloatArray::SafeDownCast(pd->GetPoints()->GetData());
    auto* nrm = vtkFloatArray::SafeDownCast(pd->GetPointData()->GetNormals());
    if (pos == nullptr) continue;
    // The chunks' corners are triangle after triangle (the cells are the identity).
    const vtkIdType n = pd->GetNumberOfPolys();
    for (vtkIdType t = 0; t < n; ++t) {
      float p9[9], n9[9] = {};
      for (int i = 0; i < 9; ++i) {
        p9[i] = pos->GetValue(9 * t + i);
        if (nrm != nullptr) n9[i] = nrm->GetValue(9 * t + i);
      }
      f(p9, n9);
    }
  }
}

/// Every shown triangle's 9 position and 9 normal floats (as the mapper gets them, raw bits),
/// hashed per triangle and summed: independent of the order of chunks and triangles, changed by
/// any bit of any corner or normal.
inline std::uint64_t surfaceChecksum(const render::BoneScene& scene) {
  std::uint64_t sum = 0;
  forEachShownTriangle(scene, [&](const float* pos, const float* nrm) {
    std::uint64_t h = 0x9E3779B97F4A7C15ull;
    for (int i = 0; i < 9; ++i) {
      std::uint32_t a = 0, b = 0;
      std::memcpy(&a, &pos[i], 4);
      std::memcpy(&b, &nrm[i], 4);
      h = core::mix64(h ^ ((std::uint64_t{a} << 32) | b));
    }
    sum += h;
  });
  return sum;
}

/// --scratch-diff: how a scene differs from one built from scratch.
struct ScratchDiff {
  std::size_t differences = 0;  ///< triangles the two do not share (both ways)
  std::size_t triangles = 0;    ///< shown by the from-scratch scene
};

/// --scratch-diff: the triangles that `scene` and a scene built from scratch from its capsules
/// on `mesh` do not share (both ways), each compared bit for bit as the least rotation of its
/// corners (position then normal per corner, the winding kept). 0: the incremental update
/// shows what a fresh extraction would.
inline ScratchDiff scratchDifferences(const render::BoneScene& scene,
                                      const core::HierarchicalMesh& mesh) {
  render::BoneScene full;
  full.setSmoothCuts(scene.smoothCuts());
  for (const core::Capsule& c : scene.erodedCapsules()) full.addErodedCapsule(c);
  full.setMesh(mesh);
  using Bits = std::array<std::uint32_t, 18>;
  auto bits = [](const render::BoneScene& s) {
    std::vector<Bits> out;
    forEachShownTriangle(s, [&](const float* pos, const float* nrm) {
      Bits best{};
      for (int first = 0; first < 3; ++first) {
        Bits r{};
        for (int k = 0; k < 3; ++k) {
          const int c = (first + k) % 3;
          std::memcpy(&r[6 * k], &pos[3 * c], 12);
          std::memcpy(&r[6 * k + 3], &nrm[3 * c], 12);
        }
        if (first == 0 || r < best) best = r;
      }
      out.push_back(best);
    });
    std::sort(out.begin(), out.end());
    return out;
  };
  const std::vector<Bits> a = bits(scene), b = bits(full);
  std::vector<Bits> d;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d));
  return {d.size(), b.size()};
}

}  // namespace tetdrill::bench
