// SPDX-License-Identifier: AGPL-3.0-or-later
// HierarchicalMesh, the public face of the erosion engine (paper §2.1, §3.2): parameter checks
// and a call into the algorithm that does the work (see hierarchy_state.h for the map).
#include "tetdrill/core/hierarchical_mesh.h"

#include <cmath>
#include <string>
#include <thread>
#include <utility>

#include "carve_walk.h"
#include "erosion.h"
#include "fragments.h"
#include "hierarchy_state.h"
#include "neighbours.h"
#include "point_merger.h"
#include "protection_walk.h"
#include "surface_walk.h"

namespace tetdrill::core {

namespace {
void checkThreads(int threads) {
  if (threads < 1 || threads > 64) {
    throw InputError("threads: " + std::to_string(threads) + " is out of range 1..64");
  }
}
}  // namespace

// ---- public API ------------------------------------------------------------------------------

HierarchicalMesh::HierarchicalMesh(TetMesh mesh, ErosionParams params)
    : impl_(std::make_unique<Impl>()) {
  if (params.dMax < 0 || params.dMax > scheme::kMaxDepth) {
    throw InputError("dmax: " + std::to_string(params.dMax) + " is out of range 0.." +
                     std::to_string(scheme::kMaxDepth));
  }
  if (!std::isfinite(params.aMin) || params.aMin < 0) {
    throw InputError("amin: must be a finite number >= 0");
  }
  if (params.treeTableDepth < 0 || params.treeTableDepth > 6) {
    throw InputError("tree table depth: " + std::to_string(params.treeTableDepth) +
                     " is out of range 0..6");
  }
  checkThreads(params.threads);
  validateAndOrient(mesh);
  impl_->mesh = std::move(mesh);
  impl_->params = params;
  impl_->treeTable = TreeTable::shared(params.treeTableDepth);
  impl_->init();
}

HierarchicalMesh::HierarchicalMesh(const HierarchicalMesh& o)
    : impl_(std::make_unique<Impl>(*o.impl_)) {}
HierarchicalMesh& HierarchicalMesh::operator=(const HierarchicalMesh& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
HierarchicalMesh::HierarchicalMesh(HierarchicalMesh&&) noexcept = default;
HierarchicalMesh& HierarchicalMesh::operator=(HierarchicalMesh&&) noexcept = default;
HierarchicalMesh::~HierarchicalMesh() = default;

const TetMesh& HierarchicalMesh::rootMesh() const { return impl_->mesh; }
const Adjacency& HierarchicalMesh::adjacency() const { return impl_->adj; }
const ErosionParams& HierarchicalMesh::params() const { return impl_->params; }
int autoErosionThreads(unsigned hardwareThreads) { return hardwareThreads >= 4 ? 2 : 1; }

int autoErosionThreads() { return autoErosionThreads(std::thread::hardware_concurrency()); }

void HierarchicalMesh::setThreads(int threads) {
  checkThreads(threads);
  impl_->params.threads = threads;
}

StepResult HierarchicalMesh::erode(const Capsule& tool) { return hierarchy::erode(*impl_, tool); }

StepResult HierarchicalMesh::erode(const Capsule& tool, ErosionBudget& budget) {
  return hierarchy::erodeWithBudget(*impl_, tool, budget);
}

CarveResult HierarchicalMesh::carve(const CarveField& field, const CarveParams& params) {
  return hierarchy::carve(*impl_, field, params);
}

double HierarchicalMesh::initialVolumeMm3() const { return impl_->initialVolume; }
double HierarchicalMesh::remainingVolumeMm3() const { return impl_->remaining(); }
HierarchyStats HierarchicalMesh::stats() const { return impl_->stats(); }

bool HierarchicalMesh::isBorderRoot(std::uint32_t root) const { return impl_->hasVisible(root); }

void HierarchicalMesh::forEachVisibleTriangle(std::uint32_t root, std::uint64_t cells,
                                              VisibleTriangleSink& sink) const {
  if (root >= impl_->nRoots())
    throw InputError("forEachVisibleTriangle: no root " + std::to_string(root));
  hierarchy::visibleInCells(*impl_, root, cells, sink);
}

void HierarchicalMesh::appendVisibleTriangles(std::uint32_t root, SurfaceMesh& out) const {
  hierarchy::PointMerger merger(impl_->mesh, out.points);
  hierarchy::appendVisible(*impl_, root, out, merger);
}

SurfaceMesh HierarchicalMesh::visibleSurface() const {
  SurfaceMesh out;
  hierarchy::PointMerger merger(impl_->mesh, out.points);
  for (std::uint32_t r = 0; r < impl_->nRoots(); ++r)
    hierarchy::appendVisible(*impl_, r, out, merger);
  return out;
}

namespace {

// The leaves of every root that `walk(h, r, fn)` visits, as a SubTetMesh.
template <class Walk>
SubTetMesh collectLeaves(const hierarchy::HierarchyState& h, Walk walk) {
  SubTetMesh out;
  hierarchy::PointMerger merger(h.mesh, out.points);
  const auto& m = h.mesh;
  for (std::uint32_t r = 0; r < h.nRoots(); ++r) {
    const auto& tet = m.tets[r];
    const float rho = m.density.empty() ? 0.0f : m.density[r];
    walk(h, r, [&](const hierarchy::LeafVisit& v) {
      std::array<std::uint32_t, 4> t{};
      for (int k = 0; k < 4; ++k) t[k] = merger.get(tet, v.lat[k]);
      if (v.sign < 0) std::swap(t[2], t[3]);
      out.tets.push_back(t);
      out.rootId.push_back(r);
      out.depth.push_back(static_cast<std::uint8_t>(v.depth));
      out.nodeIndex.push_back(v.index);
      out.density.push_back(rho);
    });
  }
  return out;
}

}  // namespace

SubTetMesh HierarchicalMesh::remainingSubTets() const {
  return collectLeaves(*impl_, [](const hierarchy::HierarchyState& h, std::uint32_t r, auto&& fn) {
    hierarchy::forEachLiveLeaf(h, r, false, fn);
  });
}

SubTetMesh HierarchicalMesh::removedSubTets() const {
  return collectLeaves(*impl_, [](const hierarchy::HierarchyState& h, std::uint32_t r, auto&& fn) {
    hierarchy::forEachErasedLeaf(h, r, fn);
  });
}

void HierarchicalMesh::setProtection(std::shared_ptr<const Protection> protection) {
  impl_->protection = std::move(protection);
  // Protected leaves stay live inside the last capsule: the incremental skip must start afresh.
  impl_->forgetSweep();
}

const Protection* HierarchicalMesh::protection() const { return impl_->protection.get(); }

bool HierarchicalMesh::verifyTreeTable() const {
  bool ok = true;
  for (std::uint32_t r = 0; r < impl_->nRoots() && ok; ++r) {
    // Every instantiated node, leaves and internal nodes alike.
    std::vector<std::pair<std::uint64_t, std::uint64_t>> stack = {{r, 0}};
    while (!stack.empty() && ok) {
      const auto [slot, index] = stack.back();
      stack.pop_back();
      ok = hierarchy::refsAgree(*impl_, r, index);
      const std::uint32_t s = impl_->pool[slot];
      if (hierarchy::isInternal(s)) {
        for (int c = 0; c < 8; ++c)
          stack.push_back({impl_->blockBase(s) + c, scheme::childIndex(index, c)});
      }
    }
  }
  return ok;
}

FragmentReport HierarchicalMesh::fragments(double minVolumeMm3, StepResult* removed) {
  return hierarchy::fragments(*impl_, minVolumeMm3, removed);
}

}  // namespace tetdrill::core
