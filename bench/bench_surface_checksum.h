// SPDX-License-Identifier: AGPL-3.0-or-later
// tetdrill-render-bench --checksum: a fingerprint of the surface a BoneScene shows, so that two
// builds of an optimisation can be compared bit for bit on the benchmark's own runs.
#pragma once
#include <cstdint>
#include <cstring>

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

/// Every shown triangle's 9 position and 9 normal floats (as the mapper gets them, raw bits),
/// hashed per triangle and summed: independent of the order of chunks and triangles, changed by
/// any bit of any corner or normal.
inline std::uint64_t surfaceChecksum(const render::BoneScene& scene) {
  auto mix = [](std::uint64_t x) {
    x ^= x >> 30;
    x *= 0xBF58476D1CE4E5B9ull;
    x ^= x >> 27;
    x *= 0x94D049BB133111EBull;
    return x ^ (x >> 31);
  };
  std::uint64_t sum = 0;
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
      std::uint64_t h = 0x9E3779B97F4A7C15ull;
      for (int i = 0; i < 9; ++i) {
        std::uint32_t a = 0, b = 0;
        const float fa = pos->GetValue(9 * t + i);
        std::memcpy(&a, &fa, 4);
        if (nrm != nullptr) {
          const float fb = nrm->GetValue(9 * t + i);
          std::memcpy(&b, &fb, 4);
        }
        h = mix(h ^ ((std::uint64_t{a} << 32) | b));
      }
      sum += h;
    }
  }
  return sum;
}

}  // namespace tetdrill::bench
