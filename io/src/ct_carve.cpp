// SPDX-License-Identifier: AGPL-3.0-or-later
// carveBone (ct_carve.h): dilated label map -> root mesh (meshBone) -> HU field carved into it.
#include "tetdrill/io/ct_carve.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>

#include "tet_subset.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/cancel.h"

namespace tetdrill::io {

double leafEdgeFactor(CarveDetail detail) {
  switch (detail) {
    case CarveDetail::kFine:
      return 0.5;
    case CarveDetail::kNormal:
      return 1.0;
    case CarveDetail::kCoarse:
      return 2.0;
  }
  return 1.0;
}

int thinExtraLevels(CarveDetail detail) {
  switch (detail) {
    case CarveDetail::kFine:
      return 1;
    case CarveDetail::kNormal:
      return 2;
    case CarveDetail::kCoarse:
      return 0;  // the cheap preset (headsq's bone is thin almost everywhere: 3 levels took 60 s)
  }
  return 2;
}

MeshingParams CarveBoneParams::defaultRootParams() {
  MeshingParams p;
  // A smoother, coarser surface than meshBone's defaults: it only has to contain the bone (the
  // margin covers the blur), and TetGen's quality bound works best on it.
  p.targetTriangles = 8000;
  p.blurSigma = 1.5;
  p.smoothingIterations = 20;
  p.tetgen.preserveSurface = false;
  // TetGen's own optimization target (-o/165). With the wide margin (carveBone) the tets that
  // miss TetGen's bounds lie at the container surface, away from the bone, and peelBadRoots
  // drops them: the roots that remain meet radius-edge <= 2 and min dihedral >= 5 deg on every
  // real CT (README, issue 11; -o/130 gave 9-13 deg but radius-edge 2.6-4.1).
  p.tetgen.maxDihedralDeg = 0.0;
  // Radius-edge bound 1.4 (1.5 left 2.06 on headsq): the kept roots stay below 2 with slack.
  p.tetgen.quality = 1.4;
  return p;
}

core::CarveField carveFieldOf(const LabelMap& labels, double thresholdHu) {
  if (labels.hu.size() != labels.numVoxels() || labels.labels.size() != labels.numVoxels()) {
    throw InputError("carve: the label map has no HU values on its grid");
  }
  // A small margin so that the sign at a voxel centre is the label's.
  constexpr float kEps = 1e-3f;
  std::vector<float> v(labels.numVoxels());
  for (std::size_t i = 0; i < v.size(); ++i) {
    const float d = labels.hu[i] - static_cast<float>(thresholdHu);
    v[i] = labels.labels[i] != 0 ? std::max(d, kEps) : std::min(d, -kEps);
  }
  core::FieldGrid g;
  g.size = labels.size;
  g.spacing = labels.spacing;
  g.origin = labels.origin;
  g.direction = labels.direction;
  return core::CarveField(g, std::move(v));
}

LabelMap dilatedLabels(const LabelMap& labels, double marginMm) {
  std::array<std::size_t, 3> k{}, n{};
  LabelMap out;
  static_cast<ImageGrid&>(out) = labels;
  for (int a = 0; a < 3; ++a) {
    k[a] = static_cast<std::size_t>(std::ceil(std::max(0.0, marginMm) / labels.spacing[a]));
    n[a] = labels.size[a] + 2 * (k[a] + 1);
    out.size[a] = n[a];
  }
  // Origin moves by (k + 1) voxels back along each axis.
  out.origin = labels.toPhysical({-double(k[0] + 1), -double(k[1] + 1), -double(k[2] + 1)});
  std::vector<std::uint8_t> m(out.numVoxels(), 0);
  for (std::size_t z = 0; z < labels.size[2]; ++z)
    for (std::size_t y = 0; y < labels.size[1]; ++y)
      for (std::size_t x = 0; x < labels.size[0]; ++x)
        m[out.index(x + k[0] + 1, y + k[1] + 1, z + k[2] + 1)] =
            labels.labels[labels.index(x, y, z)] != 0 ? 1 : 0;
  // Separable box dilation: along each axis, a voxel is set when any voxel within k[a] is.
  std::vector<std::size_t> prefix;
  for (int a = 0; a < 3; ++a) {
    const std::size_t stride = a == 0 ? 1 : a == 1 ? n[0] : n[0] * n[1];
    const std::size_t lines = out.numVoxels() / n[a];
    prefix.assign(n[a] + 1, 0);
    for (std::size_t l = 0; l < lines; ++l) {
      // The first voxel of line l: the index with coordinate a = 0.
      std::size_t start = 0;
      if (a == 0) start = l * n[0];
      if (a == 1) start = (l % n[0]) + (l / n[0]) * n[0] * n[1];
      if (a == 2) start = l;
      for (std::size_t i = 0; i < n[a]; ++i) prefix[i + 1] = prefix[i] + m[start + i * stride];
      for (std::size_t i = 0; i < n[a]; ++i) {
        const std::size_t lo = i >= k[a] ? i - k[a] : 0, hi = std::min(n[a], i + k[a] + 1);
        m[start + i * stride] = prefix[hi] - prefix[lo] > 0 ? 1 : 0;
      }
    }
  }
  out.labels = std::move(m);
  out.hu.clear();
  out.boneVoxels = 0;
  for (const auto l : out.labels) out.boneVoxels += l;
  out.components = 1;
  return out;
}

namespace {

// The roots that may hold material (the field's bound over their box reaches 0): the others
// would be erased whole by the carve; dropping them keeps the hierarchy and the shape measures to
// the bone.
core::TetMesh rootsWithMaterial(const core::TetMesh& mesh, const core::CarveField& field,
                                core::CarveRule rule, std::size_t& dropped) {
  std::vector<std::uint8_t> keep(mesh.numTets(), 0);
  dropped = 0;
  for (std::size_t t = 0; t < mesh.numTets(); ++t) {
    core::Vec3 lo{HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi{-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
    for (int k = 0; k < 4; ++k) {
      const core::Vec3 q = field.toIndex(mesh.point(mesh.tets[t][k]));
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], q[a]);
        hi[a] = std::max(hi[a], q[a]);
      }
    }
    double mn = 0.0, mx = 0.0;
    field.bounds(lo, hi, rule, mn, mx);
    keep[t] = mx < 0.0 ? 0 : 1;
    dropped += 1 - keep[t];
  }
  return keptTets(mesh, keep);
}

}  // namespace

CarvedBone carveBone(const CtVolume& ct, const LabelMap& labels, double thresholdHu,
                     const CarveBoneParams& params, const std::atomic<bool>* cancel) {
  const double largest = std::max({labels.spacing[0], labels.spacing[1], labels.spacing[2]});
  const double margin = params.marginMm > 0 ? params.marginMm : std::max(8.0, 4.0 * largest);
  const core::CarveField field = carveFieldOf(labels, thresholdHu);
  const LabelMap dilated = dilatedLabels(labels, margin);
  throwIfCancelled(cancel, "carving");
  MeshingResult roots = meshBone(ct, dilated, params.roots, {}, cancel);
  throwIfCancelled(cancel, "carving");
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpuStart = std::clock();
  core::ErosionParams ep;
  ep.dMax = std::max(ep.dMax, params.maxDepth);
  std::size_t dropped = 0;
  core::TetMesh withMaterial = rootsWithMaterial(roots.mesh, field, params.rule, dropped);
  if (withMaterial.tets.empty()) throw InputError("carving: no root tet holds bone");
  roots.stats.notes.push_back("dropped " + std::to_string(dropped) + " root tets without bone");
  if (params.peelMinDihedralDeg > 0 || params.peelMaxRadiusEdge > 0) {
    const double minDih = params.peelMinDihedralDeg > 0 ? params.peelMinDihedralDeg : 0.0;
    const double maxRe = params.peelMaxRadiusEdge > 0 ? params.peelMaxRadiusEdge : HUGE_VAL;
    std::size_t peeled = 0;
    withMaterial =
        peelBadRoots(withMaterial, labels, field, params.rule, minDih, maxRe, true, peeled);
    roots.stats.notes.push_back("dropped " + std::to_string(peeled) +
                                " ill-shaped boundary root tets that no bone reaches");
    if (params.peelMayTrimCarve) {
      withMaterial =
          peelBadRoots(withMaterial, labels, field, params.rule, minDih, maxRe, false, peeled);
      roots.stats.notes.push_back("dropped " + std::to_string(peeled) +
                                  " ill-shaped boundary root tets that hold no kept voxel centre");
    }
  }
  core::HierarchicalMesh hm(std::move(withMaterial), ep);
  const double mean = (labels.spacing[0] + labels.spacing[1] + labels.spacing[2]) / 3.0;
  core::CarveParams cp;
  cp.leafEdgeMm = params.leafEdgeMm > 0 ? params.leafEdgeMm : leafEdgeFactor(params.detail) * mean;
  cp.maxDepth = params.maxDepth;
  cp.rule = params.rule;
  cp.threads = params.threads;
  cp.eraseWalk = params.eraseWalk;
  cp.thinExtraLevels =
      params.thinExtraLevels >= 0 ? params.thinExtraLevels : thinExtraLevels(params.detail);
  const core::CarveResult carved = hm.carve(field, cp);
  if (hm.remainingVolumeMm3() <= 0.0) throw InputError("carving: no bone is left after carving");
  CarvedBone out{std::move(roots), std::move(hm), carved, margin, cp.leafEdgeMm, 0.0};
  out.carveSeconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  out.carveCpuSeconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  return out;
}

}  // namespace tetdrill::io
