// SPDX-License-Identifier: AGPL-3.0-or-later
// Material resistance (ErosionBudget, the simulator's mode; not in the paper): one step with the
// CollectForBudget strategy (erosion.h). The walk refines the frontier as the plain step does but
// erases nothing; then the candidates are erased nearest the tool axis first, each costing
// V * specificEnergy * max(rho, minDensityHu) / 1000 J, until the next one costs more than the
// energy left (which carries over to the next step).
#include <algorithm>
#include <cmath>

#include "erosion.h"

namespace tetdrill::core::hierarchy {

namespace {

using Candidate = CollectForBudget::Candidate;

// Nearest first; ties by root, then node index (a total order: the result is deterministic).
bool nearerFirst(const Candidate& a, const Candidate& b) {
  if (a.dist2 != b.dist2) return a.dist2 < b.dist2;
  if (a.root != b.root) return a.root < b.root;
  return a.index < b.index;
}

// Erases the candidates in order while the energy lasts. A candidate found again by index
// (locate, with the Tree Table) that an earlier one already erased (no longer instantiated, or
// no live volume left) is skipped and costs nothing.
// Returns false when the energy ran out; then `firstKept2` is the squared axis distance of the
// candidate it stopped at and `lastErased2` that of the farthest one erased (untouched when none
// was).
bool spendBudget(HierarchyState& h, const std::vector<Candidate>& cands, ErosionBudget& budget,
                 double& lastErased2, double& firstKept2) {
  for (const Candidate& c : cands) {
    std::uint64_t slot = 0;
    int depth = 0;
    std::array<NbRef, 4> refs;
    if (!locate(h, c.root, c.index, slot, depth, refs)) continue;
    const std::uint64_t units = h.liveUnitsBelow(slot, depth);
    if (units == 0) continue;
    const double vol = h.rootVolume[c.root] * static_cast<double>(units) * kUnitScale;
    const double rho =
        h.mesh.density.empty() ? 1000.0 : static_cast<double>(h.mesh.density[c.root]);
    const double cost =
        vol * budget.specificEnergyJPerMm3 * std::max(rho, budget.minDensityHu) / 1000.0;
    if (cost > budget.energyJ) {  // nearest first: the rest waits for more work
      firstKept2 = c.dist2;
      return false;
    }
    budget.energyJ -= cost;
    lastErased2 = c.dist2;
    if (isInternal(h.pool[slot])) {
      eraseSubtree(h, c.root, slot, c.index, depth, refs);
    } else {
      eraseLeaf(h, c.root, slot, c.index, depth, refs);
    }
  }
  return true;
}

}  // namespace

StepResult erodeWithBudget(HierarchyState& h, const Capsule& capsule, ErosionBudget& budget) {
  const CapsuleQuery tool(capsule);
  StepResult res;
  h.step = &res;
  h.clearChanged();
  // Not all of the capsule is erased: the next plain step cannot skip what it holds.
  h.forgetSweep();
  CollectForBudget collect;
  walkFrontier(h, tool, collect);
  std::sort(collect.candidates.begin(), collect.candidates.end(), nearerFirst);
  double lastErased2 = -1.0, firstKept2 = 0.0;
  const bool all = spendBudget(h, collect.candidates, budget, lastErased2, firstKept2);
  h.step = nullptr;
  h.takeChanged(res);
  if (!all) {
    // The capsule really cut (StepResult::cutRadiusMm): every candidate nearer the axis than
    // this was erased, none farther (ties aside).
    res.budgetLimited = true;
    const double kept = std::sqrt(firstKept2);
    const double erased = lastErased2 >= 0.0 ? std::sqrt(lastErased2) : kept;
    res.cutRadiusMm = std::min(capsule.radius, 0.5 * (erased + kept));
  }
  return res;
}

}  // namespace tetdrill::core::hierarchy
