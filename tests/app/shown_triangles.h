// SPDX-License-Identifier: AGPL-3.0-or-later
// The triangles a BoneScene shows, as its mappers get them (float positions and normals, chunk by
// chunk in poly data order), for the render tests that compare scenes triangle by triangle.
#pragma once
#include <vtkActor.h>
#include <vtkCellArray.h>
#include <vtkDataArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <vector>

#include "render_scenes.h"
#include "tetdrill/core/smooth_surface.h"
#include "tetdrill/render/bone_scene.h"

namespace tetdrill::test {

using ShownPoint = std::array<float, 3>;

struct ShownTriangle {
  std::array<ShownPoint, 3> p{};  ///< corners (mm, patient frame)
  std::array<ShownPoint, 3> n{};  ///< corner normals (zero when the poly data has none)
};

inline std::vector<ShownTriangle> shownTriangles(const render::BoneScene& scene) {
  std::vector<ShownTriangle> out;
  for (vtkProp* prop : scene.surfaceProps()) {
    auto* actor = vtkActor::SafeDownCast(prop);
    vtkPolyData* pd = vtkPolyData::SafeDownCast(actor->GetMapper()->GetInputDataObject(0, 0));
    if (pd == nullptr || pd->GetNumberOfPolys() == 0) continue;
    vtkDataArray* normals = pd->GetPointData()->GetNormals();
    vtkCellArray* polys = pd->GetPolys();
    vtkIdType count = 0;
    const vtkIdType* ids = nullptr;
    for (polys->InitTraversal(); polys->GetNextCell(count, ids);) {
      ShownTriangle t;
      for (int k = 0; k < 3; ++k) {
        double x[3], n[3] = {0.0, 0.0, 0.0};
        pd->GetPoint(ids[k], x);
        if (normals != nullptr) normals->GetTuple(ids[k], n);
        for (int d = 0; d < 3; ++d) {
          t.p[k][d] = static_cast<float>(x[d]);  // the points are floats: exact
          t.n[k][d] = static_cast<float>(n[d]);
        }
      }
      out.push_back(t);
    }
  }
  return out;
}

/// A shown triangle as raw bits: the least of its 3 rotations (the winding kept), each corner its
/// position then its normal. Scenes that agree bit for bit agree on these, whatever the order of
/// their chunks, triangles or corners (a triangle with two equal corners too: there swapping the
/// other two is a rotation).
using TriangleBits = std::array<std::uint32_t, 18>;

inline TriangleBits triangleBits(const ShownTriangle& t) {
  std::array<std::array<std::uint32_t, 6>, 3> c{};
  for (int k = 0; k < 3; ++k) {
    std::memcpy(&c[k][0], t.p[k].data(), sizeof t.p[k]);
    std::memcpy(&c[k][3], t.n[k].data(), sizeof t.n[k]);
  }
  TriangleBits out{};
  for (int first = 0; first < 3; ++first) {
    TriangleBits r{};
    for (int k = 0; k < 3; ++k) {
      for (int d = 0; d < 6; ++d) r[6 * k + d] = c[(first + k) % 3][d];
    }
    if (first == 0 || r < out) out = r;
  }
  return out;
}

/// triangleBits of every triangle `scene` shows, sorted.
inline std::vector<TriangleBits> sceneTriangleBits(const render::BoneScene& scene) {
  std::vector<TriangleBits> out;
  for (const ShownTriangle& t : shownTriangles(scene)) out.push_back(triangleBits(t));
  std::sort(out.begin(), out.end());
  return out;
}

/// Triangles of `scene` and of a scene built from scratch from its capsules on `mesh` (render
/// cells of depth 2) that the other does not have (both ways); `triangles`: the from-scratch
/// scene's count.
inline std::size_t differenceFromScratch(const render::BoneScene& scene,
                                         const core::HierarchicalMesh& mesh,
                                         std::size_t& triangles) {
  render::BoneScene full;
  buildFromScratch(full, scene, mesh, 2);
  const std::vector<TriangleBits> a = sceneTriangleBits(scene), b = sceneTriangleBits(full);
  triangles = b.size();
  std::vector<TriangleBits> d;
  std::set_symmetric_difference(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(d));
  return d.size();
}

/// The corners only.
inline std::vector<std::array<ShownPoint, 3>> shownCorners(const render::BoneScene& scene) {
  std::vector<std::array<ShownPoint, 3>> out;
  for (const ShownTriangle& t : shownTriangles(scene)) out.push_back(t.p);
  return out;
}

/// A smooth scene and an exact-face one built from scratch from the same capsules and mesh: the
/// same extraction order, so their triangles pair up one to one.
inline void buildSmoothAndExact(render::BoneScene& smooth, render::BoneScene& exact,
                                const core::HierarchicalMesh& mesh,
                                const std::vector<core::Capsule>& caps) {
  exact.setSmoothCuts(false);
  for (const core::Capsule& c : caps) {
    smooth.addErodedCapsule(c);
    exact.addErodedCapsule(c);
  }
  smooth.setMesh(mesh, 2);
  exact.setMesh(mesh, 2);
}

}  // namespace tetdrill::test
