// SPDX-License-Identifier: AGPL-3.0-or-later
// Material resistance (ErosionBudget, the simulator's mode; not in the paper): one step with the
// CollectForBudget strategy (erosion.h). The walk refines the frontier as the plain step does but
// erases nothing; then the candidates are erased nearest the tool axis first, each costing
// V * specificEnergy * max(rho, minDensityHu) / 1000 J, while the energy lasts (what is left
// carries over to the next step).
//
// When the energy does not reach every candidate, the step cuts the capsule with the tool's axis
// and a smaller radius rho (StepResult::cutRadiusMm), and removes exactly what a plain step with
// that capsule would remove: the limit cells whose centroid lies within rho of the axis. The
// candidates never overlap (the walk stops at a node it takes). A coarse one (internal, or a leaf
// above the limit: the walk found it inside the burr's capsule) is erased whole only when all of
// it lies within rho; one that straddles rho, or reaches inside it from farther out, is split
// (refined, or its children taken) and its children become candidates, until none does. Then
// rho lies midway between the last candidate the energy pays for (nearest first) and the next,
// and the step costs exactly what it erased (README, "Steps the energy budget limits"). Only the
// candidates up to the first that does not fit are ordered (a heap: a step erases few of many).
#include <algorithm>
#include <cmath>

#include "erosion.h"
#include "erosion_walk.h"

namespace tetdrill::core::hierarchy {

namespace {

using Candidate = CollectForBudget::Candidate;

// Nearest first; ties by root, then node index (a total order: the result is deterministic).
bool nearerFirst(const Candidate& a, const Candidate& b) {
  if (a.dist2 != b.dist2) return a.dist2 < b.dist2;
  if (a.root != b.root) return a.root < b.root;
  return a.index < b.index;
}

// The energy that erasing the live volume below `slot` (a node of root r at `depth`) costs.
double costOf(const HierarchyState& h, std::uint32_t r, std::uint64_t slot, int depth,
              const ErosionBudget& budget) {
  const std::uint64_t units = h.liveUnitsBelow(slot, depth);
  const double vol = h.rootVolume[r] * static_cast<double>(units) * kUnitScale;
  const double rho = h.mesh.density.empty() ? 1000.0 : static_cast<double>(h.mesh.density[r]);
  return vol * budget.specificEnergyJPerMm3 * std::max(rho, budget.minDensityHu) / 1000.0;
}

// Erases candidate c (a live leaf or an internal node; the candidates never overlap: the walk
// stops at a node it takes).
void eraseCandidate(HierarchyState& h, const Candidate& c) {
  std::uint64_t slot = 0;
  int depth = 0;
  std::array<NbRef, 4> refs;
  if (!locate(h, c.root, c.index, slot, depth, refs)) return;
  if (isInternal(h.pool[slot])) {
    eraseSubtree(h, c.root, slot, c.index, depth, refs);
  } else if (isLiveLeaf(h.pool[slot])) {
    eraseLeaf(h, c.root, slot, c.index, depth, refs);
  }
}

// The candidates of a step the energy limits, split until the cut radius separates them.
class CutSearch {
 public:
  struct Extra {
    double cost;   // J, its live volume (< 0: not computed yet)
    double hi2;    // coarse: the largest squared distance of a vertex from the axis
    double lo;     // coarse: no point of it is nearer the axis than this (mm)
    bool coarse;   // internal or refinable: a plain step could cut it in part
    bool dropped;  // split: its children are candidates instead
    bool inSeq;    // in seq_ (taken off the near heap this round)
  };

  // The buffers of one search (kept by the thread between steps: allocating them afresh cost
  // more than the search, in page faults).
  struct Scratch {
    std::vector<Candidate> cands;  // the walk's candidates, then the children of split ones
    std::vector<Extra> extra;
    std::vector<std::uint32_t> nearHeap, reachHeap, seq, split, aside;
  };

  // Heap orders: the nearest centroid (nearerFirst), the least reach (lo, then the index) on top.
  struct FartherFirst {
    const Scratch* s;
    bool operator()(std::uint32_t a, std::uint32_t b) const {
      return nearerFirst(s->cands[b], s->cands[a]);
    }
  };
  struct FartherReach {
    const Scratch* s;
    bool operator()(std::uint32_t a, std::uint32_t b) const {
      const double la = s->extra[a].lo, lb = s->extra[b].lo;
      return la != lb ? la > lb : a > b;
    }
  };
  [[nodiscard]] FartherFirst fartherFirst() const { return {&s_}; }
  [[nodiscard]] FartherReach fartherReach() const { return {&s_}; }

  // Searches the candidates in s.cands (the walk's), to which it appends.
  CutSearch(HierarchyState& h, const CapsuleQuery& tool, const ErosionBudget& budget, Scratch& s)
      : h_(h), tool_(tool), budget_(budget), s_(s) {
    double mag = 1.0 + tool.radius;
    for (int j = 0; j < 3; ++j) mag += std::max(std::abs(tool.a[j]), std::abs(tool.b[j]));
    margin_ = 1e-9 * mag;
    s_.extra.clear();
    s_.nearHeap.clear();
    s_.reachHeap.clear();
    s_.seq.clear();
    const std::size_t n = s_.cands.size();
    for (std::size_t i = 0; i < n; ++i) {
      s_.extra.push_back(extraOf(s_.cands[i]));
      s_.nearHeap.push_back(static_cast<std::uint32_t>(i));
      if (s_.extra[i].coarse) s_.reachHeap.push_back(static_cast<std::uint32_t>(i));
    }
    std::make_heap(s_.nearHeap.begin(), s_.nearHeap.end(), fartherFirst());
    std::make_heap(s_.reachHeap.begin(), s_.reachHeap.end(), fartherReach());
  }

  // Finds the candidates the energy pays for, nearest first, splitting the coarse ones that
  // straddle the cut radius until none does. Returns whether the energy limits the step: then
  // take() lists what to erase, `cutRadius` is the radius and `left` the energy left after it.
  // Else every candidate fits (split or not: after splits only rounding can make that happen).
  bool settle(double energyJ, double& cutRadius, double& left) {
    for (;;) {
      std::size_t k = 0;
      if (!order(energyJ, left, k)) return false;
      double r = 0.0, r2 = 0.0;
      k = separate(k, r, r2);
      if (!splitAcross(k, r, r2)) {
        s_.seq.resize(k);
        left = energyJ;
        for (const std::uint32_t i : s_.seq) left -= s_.extra[i].cost;
        cutRadius = r;
        return true;
      }
    }
  }

  // After settle(): the candidates to erase, in order (when it returned false without a split:
  // all of the walk's, nearest first, and `left` is the energy left after them all).
  [[nodiscard]] bool splitAny() const { return splitAny_; }
  [[nodiscard]] std::size_t takeCount() const { return s_.seq.size(); }
  [[nodiscard]] const Candidate& take(std::size_t i) const { return s_.cands[s_.seq[i]]; }

 private:
  void push(const Candidate& c) {
    const auto i = static_cast<std::uint32_t>(s_.cands.size());
    s_.cands.push_back(c);
    s_.extra.push_back(extraOf(c));
    s_.nearHeap.push_back(i);
    std::push_heap(s_.nearHeap.begin(), s_.nearHeap.end(), fartherFirst());
    if (s_.extra[i].coarse) {
      s_.reachHeap.push_back(i);
      std::push_heap(s_.reachHeap.begin(), s_.reachHeap.end(), fartherReach());
    }
  }

  [[nodiscard]] Extra extraOf(const Candidate& c) const {
    const std::uint32_t s = h_.pool[c.slot];
    Extra e{-1.0,  0.0,  0.0, isInternal(s) || frontier::refinable(h_.params, c.depth, c.p),
            false, false};
    if (e.coarse) {
      const Vec3 g = centroid(c.p);
      double rr = 0.0;
      for (const Vec3& q : c.p) {
        e.hi2 = std::max(e.hi2, segDist2(tool_, q));
        rr = std::max(rr, dot(sub(q, g), sub(q, g)));
      }
      // The distance from the axis is 1-Lipschitz and every point lies within sqrt(rr) of g.
      e.lo = std::sqrt(c.dist2) - std::sqrt(rr) - margin_;
    }
    return e;
  }

  double cost(std::uint32_t i) {
    Extra& e = s_.extra[i];
    if (e.cost < 0.0)
      e.cost = costOf(h_, s_.cands[i].root, s_.cands[i].slot, s_.cands[i].depth, budget_);
    return e.cost;
  }

  // seq_: the candidates not split that the energy pays for, nearest first, each while it fits
  // (the first k), then the first that does not fit. Only these come off the near heap (a step
  // erases few of many). Returns false when every candidate fits.
  bool order(double energyJ, double& left, std::size_t& k) {
    for (const std::uint32_t i : s_.seq) {  // last round's, not split: back on the heap
      s_.extra[i].inSeq = false;
      if (s_.extra[i].dropped) continue;
      s_.nearHeap.push_back(i);
      std::push_heap(s_.nearHeap.begin(), s_.nearHeap.end(), fartherFirst());
    }
    s_.seq.clear();
    left = energyJ;
    while (!s_.nearHeap.empty()) {
      const std::uint32_t i = s_.nearHeap.front();
      std::pop_heap(s_.nearHeap.begin(), s_.nearHeap.end(), fartherFirst());
      s_.nearHeap.pop_back();
      if (s_.extra[i].dropped) continue;
      s_.seq.push_back(i);
      s_.extra[i].inSeq = true;
      const double c = cost(i);
      if (c > left) {
        k = s_.seq.size() - 1;
        return true;
      }
      left -= c;
    }
    return false;
  }

  // The cut radius between candidate k - 1 and candidate k of seq_ (the axis and candidate 0
  // for k = 0): midway, with r^2 >= the one's squared distance and < the other's, as the plain
  // walk tests (dist2 <= r2). Equal distances (rows of sub-tets along a long capsule in a
  // regular mesh) cannot be separated: then r is their distance, the energy erases as many of
  // them as it pays for, in node order, and the others stay on the cut capsule's boundary. When
  // rounding alone defeats the midpoint, k moves back.
  std::size_t separate(std::size_t k, double& r, double& r2) const {
    for (;; --k) {
      const double dk = s_.cands[s_.seq[k]].dist2;
      const double dPrev = k > 0 ? s_.cands[s_.seq[k - 1]].dist2 : 0.0;
      r = std::min(tool_.radius, 0.5 * (std::sqrt(dPrev) + std::sqrt(dk)));
      r2 = r * r;
      if (dPrev <= r2 && r2 < dk) return k;
      if (k > 0 && dPrev == dk) {
        r = std::min(tool_.radius, std::sqrt(dk));
        r2 = r * r;
        return k;
      }
      if (k == 0) {  // candidate 0's centroid on the axis: a radius of 0 cuts nothing
        r = r2 = 0.0;
        return 0;
      }
    }
  }

  // Splits every coarse candidate that straddles the radius r: one of the first k with a vertex
  // beyond it (a plain step would not erase it whole), or one of the others that may reach
  // inside it (a plain step would cut part of it); and candidate k when coarse, so that the
  // nearest part of it that the energy pays goes next time round. Returns whether any was split.
  bool splitAcross(std::size_t k, double r, double r2) {
    std::vector<std::uint32_t>& split = s_.split;
    split.clear();
    for (std::size_t j = 0; j < s_.seq.size(); ++j) {
      const std::uint32_t i = s_.seq[j];
      const Extra& e = s_.extra[i];
      if (e.coarse && (j < k ? e.hi2 > r2 : (j == k || e.lo <= r))) split.push_back(i);
    }
    // The others that may reach inside r: off the reach heap, least reach first.
    s_.aside.clear();
    while (!s_.reachHeap.empty() && s_.extra[s_.reachHeap.front()].lo <= r) {
      const std::uint32_t i = s_.reachHeap.front();
      std::pop_heap(s_.reachHeap.begin(), s_.reachHeap.end(), fartherReach());
      s_.reachHeap.pop_back();
      if (s_.extra[i].dropped) continue;
      if (s_.extra[i].inSeq) {
        s_.aside.push_back(i);  // decided above; may reach inside a later round's radius
      } else {
        split.push_back(i);
      }
    }
    for (const std::uint32_t i : split) s_.extra[i].dropped = true;
    for (const std::uint32_t i : s_.aside) {
      if (s_.extra[i].dropped) continue;
      s_.reachHeap.push_back(i);
      std::push_heap(s_.reachHeap.begin(), s_.reachHeap.end(), fartherReach());
    }
    // Split candidates still on the near heap stay there: order() skips them.
    for (const std::uint32_t i : split) splitNode(i);
    splitAny_ = splitAny_ || !split.empty();
    return !split.empty();
  }

  // Candidate i's children become candidates (a live leaf is refined first).
  void splitNode(std::uint32_t i) {
    s_.extra[i].dropped = true;
    const Candidate c = s_.cands[i];  // a copy: push() grows cands
    if (isLiveLeaf(h_.pool[c.slot])) {
      std::uint64_t slot = 0;
      int depth = 0;
      std::array<NbRef, 4> refs;
      if (!locate(h_, c.root, c.index, slot, depth, refs)) return;
      refine(h_, c.root, slot, c.index, refs);
      h_.markCells(c.root, cellsOfIndex(c.index, c.depth));
    }
    std::array<Vec3, 10> pts;
    for (int k = 0; k < 4; ++k) pts[k] = c.p[k];
    for (int e = 0; e < 6; ++e) {
      pts[4 + e] = mid(c.p[frontier::kEdges[e][0]], c.p[frontier::kEdges[e][1]]);
    }
    const std::uint64_t base = h_.blockBase(h_.pool[c.slot]);
    for (int ch = 0; ch < 8; ++ch) {
      const std::uint32_t s = h_.pool[base + ch];
      if (isErased(s)) continue;
      Candidate cc{0.0, c.root, scheme::childIndex(c.index, ch), base + ch, c.depth + 1, {}};
      for (int k = 0; k < 4; ++k) cc.p[k] = pts[frontier::kChildPoint[ch][k]];
      cc.dist2 = segDist2(tool_, centroid(cc.p));
      if (h_.protection != nullptr && !h_.protection->isFree(cc.p)) {
        // Not provably free: as the walk does, split it further, or keep it at the limit.
        if (isInternal(s) || frontier::refinable(h_.params, cc.depth, cc.p)) {
          push(cc);
          splitNode(static_cast<std::uint32_t>(s_.cands.size() - 1));
        }
        continue;
      }
      push(cc);
    }
  }

  HierarchyState& h_;
  const CapsuleQuery& tool_;
  const ErosionBudget& budget_;
  Scratch& s_;
  double margin_ = 0.0;
  bool splitAny_ = false;
};

}  // namespace

StepResult erodeWithBudget(HierarchyState& h, const Capsule& capsule, ErosionBudget& budget) {
  const CapsuleQuery tool(capsule);
  StepResult res;
  h.step = &res;
  h.clearChanged();
  // Not all of the capsule is erased: the next plain step cannot skip what it holds.
  h.forgetSweep();
  thread_local CollectForBudget collect;
  thread_local CutSearch::Scratch scratch;
  collect.candidates.swap(scratch.cands);
  collect.candidates.clear();
  walkFrontier(h, tool, collect);
  collect.candidates.swap(scratch.cands);
  std::vector<Candidate>& cands = scratch.cands;
  const std::size_t n = cands.size();
  CutSearch search(h, tool, budget, scratch);
  double cut = 0.0, left = 0.0;
  if (search.settle(budget.energyJ, cut, left)) {
    res.budgetLimited = true;
    res.cutRadiusMm = cut;
    for (std::size_t i = 0; i < search.takeCount(); ++i) eraseCandidate(h, search.take(i));
    budget.energyJ = left;
  } else if (!search.splitAny()) {
    // Enough energy for all the walk's candidates: the step cuts the whole capsule.
    for (std::size_t i = 0; i < search.takeCount(); ++i) eraseCandidate(h, search.take(i));
    budget.energyJ = left;
  } else {
    // The same after splits (only the rounding of the split costs can do that).
    cands.resize(n);
    std::sort(cands.begin(), cands.end(), nearerFirst);
    for (const Candidate& c : cands) {
      budget.energyJ -= costOf(h, c.root, c.slot, c.depth, budget);
      eraseCandidate(h, c);
    }
  }
  h.step = nullptr;
  h.takeChanged(res);
  return res;
}

}  // namespace tetdrill::core::hierarchy
