// SPDX-License-Identifier: AGPL-3.0-or-later
// The one surface path of a device session (simulator.h, StepSurface): each eroding collision
// step extracts its changed render cells once, updates the collision surface from them and
// queues them with the step's exact capsule for the renderer; entries a full queue drops are
// owed and extracted again; the renderer merges a frame's entries.
#include <algorithm>

#include "tetdrill/haptics/simulator.h"

namespace tetdrill::haptics {

bool Simulator::popStepSurface(std::unique_ptr<StepSurface>& out) {
  StepSurface* ss = nullptr;
  if (!surfaces_.pop(ss)) return false;
  out.reset(ss);
  return true;
}

// One extraction per changed render cell, shared: the collision surface is updated from the
// triangles, then the renderer gets them with the capsule the step cut. Cells and capsules of
// entries dropped earlier (a full queue) are owed and extracted again here, so a late renderer
// catches up with the mesh as it is now.
void Simulator::publishStepSurface(double t, const core::StepResult& r, const core::Capsule* burr) {
  const bool toRenderer = publishesSurfaces();
  // What the step really cut: where the energy budget ran out, a thinner capsule than the burr
  // (its floor lies inside the burr's capsule); the smooth cut and the shading follow it.
  core::Capsule cut{};
  if (burr != nullptr) cut = core::cutCapsule(*burr, r);
  const core::Capsule* capsule = burr != nullptr ? &cut : nullptr;
  if (toRenderer && owedCells_.size() != mesh_.rootMesh().numTets()) {
    owedCells_.assign(mesh_.rootMesh().numTets(), 0);
  }
  auto ss = std::make_unique<StepSurface>();
  ss->t = t;
  // The step's roots and cells (changedRoots is sorted), merged with what earlier drops owe:
  // (root, cells, of them changed).
  struct Work {
    std::uint32_t root;
    std::uint64_t cells, changed;
  };
  std::vector<Work> work;
  work.reserve(r.changedRoots.size() + owedRoots_.size());
  for (std::size_t i = 0; i < r.changedRoots.size(); ++i) {
    const std::uint64_t cells =
        i < r.changedCells.size() ? r.changedCells[i] : core::kAllRenderCells;
    work.push_back({r.changedRoots[i], cells, cells});
  }
  bool merge = false;
  if (toRenderer && capsule != nullptr && config_.moreRenderCells) {
    nearRoots_.clear();
    nearCells_.clear();
    config_.moreRenderCells(*capsule, nearRoots_, nearCells_);
    for (std::size_t i = 0; i < nearRoots_.size() && i < nearCells_.size(); ++i) {
      if (nearRoots_[i] < owedCells_.size()) work.push_back({nearRoots_[i], nearCells_[i], 0});
    }
    merge = !nearRoots_.empty();
  }
  if (toRenderer && !owedRoots_.empty()) {
    // Owed cells count as changed (what the dropped entry changed is not kept apart).
    for (std::uint32_t root : owedRoots_)
      work.push_back({root, owedCells_[root], owedCells_[root]});
    merge = true;
  }
  if (merge) {
    std::stable_sort(work.begin(), work.end(),
                     [](const Work& a, const Work& b) { return a.root < b.root; });
    std::size_t w = 0;
    for (std::size_t i = 0; i < work.size(); ++i) {
      if (w > 0 && work[w - 1].root == work[i].root) {
        work[w - 1].cells |= work[i].cells;
        work[w - 1].changed |= work[i].changed;
      } else {
        work[w++] = work[i];
      }
    }
    work.resize(w);
  }
  struct Sink final : core::VisibleTriangleSink {
    std::vector<core::VisibleTriangle>* out = nullptr;
    void add(const core::VisibleTriangle& tri) override { out->push_back(tri); }
  };
  Sink sink;
  sink.out = &ss->triangles;
  ss->roots.reserve(work.size());
  for (const Work& wk : work) {
    StepSurface::Root sr;
    sr.root = wk.root;
    sr.cells = wk.cells;
    sr.changed = wk.changed;
    sr.first = static_cast<std::uint32_t>(ss->triangles.size());
    if (mesh_.isBorderRoot(wk.root)) mesh_.forEachVisibleTriangle(wk.root, wk.cells, sink);
    sr.count = static_cast<std::uint32_t>(ss->triangles.size()) - sr.first;
    surface_.replaceCells(
        wk.root, wk.cells,
        std::span<const core::VisibleTriangle>(ss->triangles).subspan(sr.first, sr.count));
    ss->roots.push_back(sr);
  }
  if (!toRenderer) return;
  ss->capsules.swap(owedCapsules_);
  if (capsule != nullptr) ss->capsules.push_back(*capsule);
  for (std::uint32_t root : owedRoots_) owedCells_[root] = 0;
  owedRoots_.clear();
  if (surfaces_.push(ss.get())) {
    ss.release();  // the renderer owns it now
    ++surfacesPublished_;
    return;
  }
  // The renderer is behind: what this entry carried is owed to the next one that gets through.
  ++surfacesDropped_;
  for (const StepSurface::Root& sr : ss->roots) {
    if (owedCells_[sr.root] == 0) owedRoots_.push_back(sr.root);
    owedCells_[sr.root] |= sr.cells;
  }
  owedCapsules_.swap(ss->capsules);
}

StepSurface mergeStepSurfaces(const std::vector<std::unique_ptr<StepSurface>>& steps) {
  StepSurface out;
  if (steps.empty()) return out;
  out.t = steps.back()->t;
  for (const auto& s : steps)
    out.capsules.insert(out.capsules.end(), s->capsules.begin(), s->capsules.end());
  // Per root, the entries (newest first) that touch it.
  struct Ref {
    std::uint32_t root;
    std::size_t step, index;
  };
  std::vector<Ref> refs;
  for (std::size_t k = steps.size(); k-- > 0;) {
    for (std::size_t i = 0; i < steps[k]->roots.size(); ++i)
      refs.push_back({steps[k]->roots[i].root, k, i});
  }
  std::stable_sort(refs.begin(), refs.end(),
                   [](const Ref& a, const Ref& b) { return a.root < b.root; });
  for (std::size_t i = 0; i < refs.size();) {
    StepSurface::Root merged;
    merged.root = refs[i].root;
    merged.first = static_cast<std::uint32_t>(out.triangles.size());
    std::uint64_t covered = 0;
    for (; i < refs.size() && refs[i].root == merged.root; ++i) {
      const StepSurface& s = *steps[refs[i].step];
      const StepSurface::Root& r = s.roots[refs[i].index];
      const std::uint64_t fresh = r.cells & ~covered;
      for (std::uint32_t t = 0; t < r.count; ++t) {
        const core::VisibleTriangle& tri = s.triangles[r.first + t];
        if ((fresh >> tri.cell) & 1u) out.triangles.push_back(tri);
      }
      covered |= r.cells;
      merged.changed |= r.changed;  // changed in an older entry: its newer triangles show it
    }
    merged.cells = covered;
    merged.count = static_cast<std::uint32_t>(out.triangles.size()) - merged.first;
    out.roots.push_back(merged);
  }
  return out;
}

}  // namespace tetdrill::haptics
