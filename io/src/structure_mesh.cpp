// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill mesh --structures`: bone labels join the drillable bone, tets keep their label, the
// other structures become closed surfaces.
#include <algorithm>
#include <cmath>

#include "tetdrill/core/error.h"
#include "tetdrill/io/structures.h"

namespace tetdrill::io {

CtStructures prepareCtStructures(const StructureInputs& in, const ImageGrid& ct) {
  CtStructures out;
  const LabelVolume labels = loadLabelVolume(in.labelMap);
  out.onCt = resampleLabels(labels, ct);
  LabelTable table;
  if (!in.labelTable.empty()) table = readLabelTable(in.labelTable);
  out.specs = chooseStructures(out.onCt, in.labelTable.empty() ? nullptr : &table, in.choices,
                               in.boneLabels);
  return out;
}

namespace {

// Label of layer 0 at the CT voxel nearest p; 0 outside.
std::int32_t labelAt(const LabelVolume& v, const core::Vec3& p) {
  const core::Vec3 q = v.toIndex(p);
  std::size_t idx[3];
  for (int a = 0; a < 3; ++a) {
    const long r = std::lround(q[a]);
    if (r < 0 || r >= static_cast<long>(v.size[a])) return 0;
    idx[a] = static_cast<std::size_t>(r);
  }
  return v.layers[0][v.index(idx[0], idx[1], idx[2])];
}

bool isBone(const CtStructures& s, std::int32_t label) {
  if (label == 0) return false;
  return std::any_of(s.specs.begin(), s.specs.end(), [&](const StructureSpec& sp) {
    return sp.bone && sp.segment.label == label && sp.segment.layer == 0;
  });
}

}  // namespace

std::size_t joinBoneLabels(const CtStructures& s, LabelMap& bone) {
  std::size_t added = 0;
  for (std::size_t k = 0; k < bone.size[2]; ++k)
    for (std::size_t j = 0; j < bone.size[1]; ++j)
      for (std::size_t i = 0; i < bone.size[0]; ++i) {
        auto& v = bone.labels[bone.index(i, j, k)];
        if (v != 0) continue;
        if (isBone(s, labelAt(s.onCt, bone.toPhysical({double(i), double(j), double(k)})))) {
          v = 1;
          ++added;
        }
      }
  bone.boneVoxels += added;
  return added;
}

void labelTets(const CtStructures& s, core::TetMesh& mesh) {
  mesh.material.assign(mesh.numTets(), 0);
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    core::Vec3 c{0, 0, 0};
    std::array<core::Vec3, 4> v{};
    for (int k = 0; k < 4; ++k) {
      v[k] = mesh.point(mesh.tets[t][k]);
      for (int a = 0; a < 3; ++a) c[a] += 0.25 * v[k][a];
    }
    std::int32_t label = labelAt(s.onCt, c);
    for (int k = 0; k < 4 && !isBone(s, label); ++k) label = labelAt(s.onCt, v[k]);
    mesh.material[t] = isBone(s, label) ? label : 0;
  }
}

std::vector<NamedSurface> protectedSurfaces(const CtStructures& s, const MeshingParams& params) {
  std::vector<NamedSurface> out;
  for (const auto& sp : s.specs) {
    if (sp.bone) continue;
    out.push_back({sp.segment, structureSurface(s.onCt, sp.segment, params)});
  }
  return out;
}

}  // namespace tetdrill::io
