// SPDX-License-Identifier: AGPL-3.0-or-later
// Internal to core: one erosion step (paper §3.2). The frontier walk refines every node that
// crosses the capsule's border down to d_max / a_min, and hands each node found inside the
// capsule (or, at the limit, whose centroid is inside) to a strategy:
//  - EraseOnContact (`tetdrill drill`, erosion.cpp): Erase at once;
//  - CollectForBudget (material resistance, erosion_budget.cpp): nothing is erased during the
//    walk; the candidates are erased afterwards, nearest the tool axis first, while the step's
//    energy lasts.
#pragma once
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "capsule_classify.h"
#include "erosion_sweep.h"
#include "hierarchy_state.h"
#include "neighbours.h"
#include "visibility.h"

namespace tetdrill::core::hierarchy {

// A node's same-level neighbours, computed from the parent's only when asked (most visited nodes
// never need them).
struct LazyRefs {
  const std::array<NbRef, 4>* parent = nullptr;  // null: `own` is set (a root)
  std::uint64_t parentIdx = 0;
  int child = 0;
  // Left uninitialized until set (a root's walk assigns it, get() fills a child's): every
  // visited child has a LazyRefs, and zeroing its 96 bytes showed in the profile.
  union {
    std::array<NbRef, 4> own;
  };
  LazyRefs() {}  // NOLINT(modernize-use-equals-default): `own` stays uninitialized
  const std::array<NbRef, 4>& get(std::uint32_t r) {
    if (parent) {
      childRefsInto(own, *parent, r, parentIdx, child);
      parent = nullptr;
    }
    return own;
  }
};

// A node the walk found to erode: node `idx` of root r at `depth`, in `slot`, with corners p.
struct ErodeHit {
  std::uint32_t root;
  std::uint64_t slot;
  std::uint64_t index;
  int depth;
  const std::array<Vec3, 4>& p;
  LazyRefs& refs;
};

// Strategy of the plain step: the paper's Erase, applied as soon as the walk finds the node.
struct EraseOnContact {
  // A node whose 8 children end up erased collapses into one erased leaf (less memory).
  static constexpr bool kCollapsesErasedBlocks = true;
  void take(HierarchyState& h, const CapsuleQuery& /*tool*/, const ErodeHit& n) const {
    const std::array<NbRef, 4>& refs = n.refs.get(n.root);
    if (isInternal(h.pool[n.slot])) {
      eraseSubtree(h, n.root, n.slot, n.index, n.depth, refs);
    } else {
      eraseLeaf(h, n.root, n.slot, n.index, n.depth, refs);
    }
  }
};

// Strategy of the budget step: remember the node, its distance from the tool axis and its
// corners (erosion_budget.cpp may split it later).
struct CollectForBudget {
  struct Candidate {
    double dist2;  // squared distance of the node's centroid from the capsule axis, mm^2
    std::uint32_t root;
    std::uint64_t index;
    std::uint64_t slot;
    int depth;
    std::array<Vec3, 4> p;
  };
  // Nothing is erased during the walk, so there is nothing to collapse.
  static constexpr bool kCollapsesErasedBlocks = false;
  std::vector<Candidate> candidates;
  void take(HierarchyState& /*h*/, const CapsuleQuery& tool, const ErodeHit& n) {
    candidates.push_back({segDist2(tool, centroid(n.p)), n.root, n.index, n.slot, n.depth, n.p});
  }
};

// The parallel step (ErosionParams::threads > 1): each root's walk is planned on a pool thread,
// read-only, into one of these buffers; a serial pass then applies the plans in root order.
struct PlanOp {
  // kPlane: the cached plane (erosion_walk.h) of the block at `slot` (a virtual one) in `index`.
  // kTakeChild: the take of a live leaf at d_max whose parent's neighbours are refs[refs]
  // (eraseLimitChild; the parent's refs are recorded once for all its children's takes).
  enum Kind : std::uint8_t { kRefine, kTake, kKeep, kSettle, kCollapse, kPlane, kTakeChild };
  Kind kind;
  std::int8_t depth;
  std::uint32_t refs;  // kRefine, kTake: the node's neighbours, PlanBuffer::refs[refs]
  std::uint64_t slot;  // a pool slot, or a virtual one (kVirtual in erosion_walk.h)
  std::uint64_t index;
};
// The applier (worker 1) applies the other workers' finished plans while they still plan
// (erosion_parallel.cpp, planAndApply): their buffers must not move then. Before such a worker's
// buffer grows, the worker raises `stop` and waits while the applier is `reading` one of its
// plans; the applier raises `reading` before such an apply and, when it sees `stop`, applies no
// more plans this step (thread 0 applies the rest after the join).
// Both sides are seq_cst (a store then a load of the other's flag: at least one sees the other).
struct PlanGuard {
  std::atomic<bool> stop{false};
  std::atomic<bool> reading{false};
  void beforeGrow() {
    stop.store(true);
    while (reading.load()) {
    }
  }
};
// Aligned: each thread appends to its own; two in one cache line would make both pay for it.
struct alignas(64) PlanBuffer {
  std::vector<PlanOp> ops;
  std::vector<std::array<NbRef, 4>> refs;
  std::vector<std::uint32_t> virt;  // states of the nodes the root's plan creates
  std::uint64_t visited = 0;
  std::uint64_t largestRoot = 0;  // the most nodes one root's plan visited
  std::uint64_t changes = 0;      // kRefine and kTake ops
  std::uint64_t refines = 0;      // kRefine ops
  PlanGuard* guard = nullptr;     // a worker's buffer: its growth waits for the applier's reads
  void add(PlanOp::Kind kind, std::uint64_t slot, std::uint64_t index, int depth,
           const std::array<NbRef, 4>* nb) {
    if (guard && (ops.size() == ops.capacity() || (nb && refs.size() == refs.capacity())))
        [[unlikely]] {
      guard->beforeGrow();
    }
    std::uint32_t ri = 0;
    if (nb) {
      ri = static_cast<std::uint32_t>(refs.size());
      refs.push_back(*nb);
    }
    changes += kind == PlanOp::kRefine || kind == PlanOp::kTake;
    refines += kind == PlanOp::kRefine;
    ops.push_back({kind, static_cast<std::int8_t>(depth), ri, slot, index});
  }
  // The neighbours of a node whose children's kTakeChild ops follow; returns their position.
  std::uint32_t addRefs(const std::array<NbRef, 4>& nb) {
    if (guard && refs.size() == refs.capacity()) [[unlikely]] {
      guard->beforeGrow();
    }
    refs.push_back(nb);
    return static_cast<std::uint32_t>(refs.size() - 1);
  }
  // The take of live leaf `slot` (node `index` at `depth` >= d_max), a child of the node whose
  // neighbours addRefs stored at parentRefs.
  void addChildTake(std::uint64_t slot, std::uint64_t index, int depth, std::uint32_t parentRefs) {
    if (guard && ops.size() == ops.capacity()) [[unlikely]] {
      guard->beforeGrow();
    }
    ++changes;
    ops.push_back({PlanOp::kTakeChild, static_cast<std::int8_t>(depth), parentRefs, slot, index});
  }
};
// Where root near[i]'s plan lies: ops [begin, end) of buffer `buffer`, `refines` of them kRefine.
struct RootPlan {
  int buffer = 0;
  std::size_t begin = 0, end = 0;
  std::size_t refines = 0;
};
struct ErosionScratch {
  std::vector<PlanBuffer> buffers;  // one per thread
  std::vector<RootPlan> roots;      // one per near root
  // Per near root: its plan is complete (stored with release by the thread that planned it).
  std::unique_ptr<std::atomic<std::uint8_t>[]> done;
  std::size_t doneSize = 0;
  PlanGuard guard;
  std::atomic<bool> failed{false};   // a worker's plan threw: thread 0 stops waiting for plans
  std::vector<std::uint64_t> vbase;  // apply pass: base of the v-th block a root's plan refined
};

// The frontier walk of one step over the roots near the tool (explicitly instantiated for the
// two strategies in erosion.cpp), skipping the nodes `skip` says the last step decided and, with
// `planes` (plain steps only, erosion.cpp), the nodes whose cached plane separates them from the
// tool. A non-finite or empty tool erodes nothing; returns false then.
template <class Strategy>
bool walkFrontier(HierarchyState& h, const CapsuleQuery& tool, Strategy& strategy,
                  const SweepSkip& skip = {}, bool planes = false);

// A plain step (EraseOnContact).
StepResult erode(HierarchyState& h, const Capsule& capsule);

// A step under ErosionBudget (CollectForBudget, then the nearest candidates while energy lasts;
// when it does not last, a cut radius whose plain cut the energy pays: erosion_budget.cpp).
StepResult erodeWithBudget(HierarchyState& h, const Capsule& capsule, ErosionBudget& budget);

// The plain step on params.threads > 1 threads (erosion_parallel.cpp): the same state, byte for
// byte, as the serial walk (walkFrontier). It walks the step in parallel only where that pays,
// else serially itself: when at least kParallelMinRoots roots are near the tool (h.near) and the
// last step it walked had at least kParallelMinWork of work (3/4 of it after a parallel step: no
// flapping). A step's work (erosion_parallel.cpp, stepWork): the visited nodes a second thread
// could take (at most half, none of the largest root's) less the erased and refined nodes (each
// change is applied serially, and planned then applied it costs more than the serial walk's).
// With fewer roots, or with the work in one root (the femur: 95 % of a step's nodes), one thread
// plans nearly all of it; with less work, waking the worker, the plan buffers and the serial
// apply cost more than the second core saves. bench_erosion's steps: the box's work 2,500-8,300
// (0 at 20 ms steps), Philips's 0-9,700, the femur's 0-1,930. Counts, not clocks: the choice is the
// same on every run of a path (and the state is the same either way).
void walkParallel(HierarchyState& h, const CapsuleQuery& tool, const SweepSkip& skip, bool planes);

// walkParallel's thresholds: near roots, and the last step's work.
inline constexpr std::size_t kParallelMinRoots = 24;
inline constexpr std::uint64_t kParallelMinWork = 2000;
// Whether a plain step on params.threads > 1 threads goes to walkParallel (which chooses): when
// more than one root is near the tool.
bool parallelPays(const HierarchyState& h);
// Test hooks (process-wide): the thresholds in place of kParallelMinRoots and kParallelMinWork
// (each returns the previous one), and the number of plain steps walked in parallel so far.
std::size_t setParallelMinRootsForTest(std::size_t roots);
std::uint64_t setParallelMinWorkForTest(std::uint64_t visited);
std::uint64_t parallelStepsForTest();
// Test hook (process-wide): the work (stepWork) of the last step walkParallel walked, and in
// *walked (if not null) the number of steps it walked so far.
std::uint64_t lastStepWorkForTest(std::uint64_t* walked = nullptr);
// Test hooks (process-wide) of the early apply (erosion_parallel.cpp, laterNeighbours,
// fitsCapacity): at most `roots` roots per step are applied while the workers plan (0: none;
// returns the previous limit), as when the pool's capacity runs out mid-step; and the roots
// applied early so far.
// *workers (if not null): of those, the roots a worker planned.
std::size_t setEarlyApplyLimitForTest(std::size_t roots);
std::uint64_t earlyAppliedRootsForTest(std::uint64_t* workers = nullptr);
// Test hook (process-wide): the roots of parallel steps applied by the thread that planned them
// so far, in *all (if not null) every root of those steps (planAndApply: worker 1 applies its
// own plans early, thread 0 its own after the join), and in *fromThread0 (if not null) those a
// worker took from the back of thread 0's range when its own was empty (thread 0 applies them
// after the join).
std::uint64_t ownAppliedRootsForTest(std::uint64_t* all = nullptr,
                                     std::uint64_t* fromThread0 = nullptr);
// Test hooks (process-wide): with it on (returns the previous setting), every parallel step
// starts with plan buffers of no capacity, so the workers' buffers grow while the applier (worker
// 1) applies another worker's plans (PlanGuard); the steps in which a worker's buffer grew so far.
bool setShrinkPlanBuffersForTest(bool on);
std::uint64_t planBufferGrowStopsForTest();
// Test hooks (process-wide): with the check on (returns the previous setting), every parallel
// step compares each near root's later face neighbours (erosion_parallel.cpp, laterNeighbours,
// what its early apply waits for) with a plain search of h.near at every position; the
// mismatches so far, and in *checked the roots checked.
bool setEarlyBarCheckForTest(bool on);
std::uint64_t earlyBarMismatchesForTest(std::uint64_t* checked = nullptr);
// Test hook (process-wide; counted while the check above is on): the roots applied early while a
// root between them and their last face neighbour in h.near was not planned yet (session 16's
// early apply waited for every root up to that neighbour; erosion_parallel.cpp, laterNeighbours).
std::uint64_t aheadAppliesForTest();
// Test hook (process-wide): with it on (returns the previous setting), the workers of a parallel
// step start planning when thread 0 has planned its range (planAndApply), and thread 0 takes
// none of theirs: the timing in which thread 0's plans are ready first, whatever the machine.
bool setTailFirstForTest(bool on);

}  // namespace tetdrill::core::hierarchy
