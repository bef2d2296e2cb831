// SPDX-License-Identifier: AGPL-3.0-or-later
// The parallel erosion step (ErosionParams::threads > 1): the roots near the tool are planned on
// the pool (erosion_threads.h) with the walk in plan mode (erosion_walk.h) and applied one at a
// time in root order: by worker 1 while the others plan, as their plans complete, up to thread
// 0's first, then by thread 0 after the join.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <limits>
#include <thread>

#include "erosion_threads.h"
#include "erosion_walk.h"

namespace tetdrill::core::hierarchy {

using namespace frontier;  // the frontier walk (erosion_walk.h) is what this file runs

// The apply pass wakes the pool's workers (ErosionThreads::prewake) when this many ops are left
// to apply (about 100 us of the box's apply pass: a VM's wake-up takes 50-100 us).
inline constexpr std::size_t kPrewakeOps = 1500;

// The thread that applies plans while the others plan (planAndApply): worker 1, which takes its
// roots from the front of the near list, the first to be applied, so that it applies mostly its
// own plans on the nodes its walk has just read. Thread 0 plans the rest, from the split
// (planAndApply), and applies it (and whatever the applier left) after the join, on its own nodes
// too: the next step's plans find their nodes in their own core's cache (when thread 0 applied
// every plan, the worker's walk fetched each node it read from the other core and cost twice
// thread 0's).
inline constexpr int kApplier = 1;

namespace {

std::atomic<std::size_t> gParallelMinRoots{kParallelMinRoots};  // walkParallel
std::atomic<std::uint64_t> gParallelMinWork{kParallelMinWork};  // walkParallel
std::atomic<std::uint64_t> gLastWork{0};                        // lastStepWorkForTest
std::atomic<std::uint64_t> gWalkedSteps{0};                     // lastStepWorkForTest
std::atomic<std::uint64_t> gParallelSteps{0};                   // parallelStepsForTest
std::atomic<std::size_t> gEarlyApplyLimit{~std::size_t{0}};     // per step (test hook)
std::atomic<std::uint64_t> gEarlyApplied{0};                    // roots applied early
std::atomic<std::uint64_t> gEarlyAppliedWorkers{0};             // of them, workers' plans
std::atomic<std::uint64_t> gGuardStops{0};                      // steps a worker's buffer grew in
std::atomic<std::uint64_t> gOwnApplied{0};     // roots applied by the thread that planned them
std::atomic<std::uint64_t> gParallelRoots{0};  // roots of the parallel steps
std::atomic<std::uint64_t> gWorkersTail{0};    // of them, planned by a worker in thread 0's range
std::atomic<bool> gShrinkPlanBuffers{false};   // per step (test hook)
std::atomic<bool> gCheckEarlyBar{false};       // earlyBarMismatchesForTest
std::atomic<std::uint64_t> gEarlyBarChecks{0};
std::atomic<std::uint64_t> gEarlyBarMismatches{0};
std::atomic<std::uint64_t> gAheadApplies{0};  // aheadAppliesForTest
std::atomic<bool> gTailFirst{false};          // setTailFirstForTest

// How far ahead applyPlan asks the cache for an op's node and neighbours.
inline constexpr std::size_t kApplyAhead = 6;

// The serial pass of a parallel step: root r's plan, applied as the serial walk would have
// changed the state (the same calls in the same order).
void applyPlan(HierarchyState& h, std::uint32_t r, const PlanBuffer& b, const RootPlan& rp,
               std::vector<std::uint64_t>& vbase) {
  vbase.clear();
  const auto real = [&vbase](std::uint64_t slot) {
    if (!(slot & kVirtual)) return slot;
    const std::uint64_t v = slot & ~kVirtual;
    return vbase[v >> 3] + (v & 7);
  };
  ParentNeighbourPaths paths;  // kTakeChild: the neighbour paths of the parent refs[pathsOf]
  std::uint32_t pathsOf = std::numeric_limits<std::uint32_t>::max();
  for (std::size_t i = rp.begin; i < rp.end; ++i) {
    const PlanOp& op = b.ops[i];
    if (i + kApplyAhead < rp.end) {
      // A hint only: the node and neighbours an op a few ahead reads, planned a while ago.
      const PlanOp& ahead = b.ops[i + kApplyAhead];
      if (!(ahead.slot & kVirtual)) __builtin_prefetch(h.pool.data() + ahead.slot);
      __builtin_prefetch(b.refs.data() + ahead.refs);
    }
    const std::uint64_t slot = real(op.slot);
    switch (op.kind) {
      case PlanOp::kRefine:
        refine(h, r, slot, op.index, b.refs[op.refs]);
        h.markCells(r, cellsOfIndex(op.index, op.depth));
        vbase.push_back(h.blockBase(h.pool[slot]));
        break;
      case PlanOp::kTake:
        if (isInternal(h.pool[slot])) {
          eraseSubtree(h, r, slot, op.index, op.depth, b.refs[op.refs]);
        } else {
          eraseLeaf(h, r, slot, op.index, op.depth, b.refs[op.refs]);
        }
        break;
      case PlanOp::kTakeChild:
        // The serial walk keeps one ParentNeighbourPaths per visit of the parent: its children's
        // takes share refs[op.refs].
        if (op.refs != pathsOf) {
          paths.reset();
          pathsOf = op.refs;
        }
        eraseLimitChild(h, r, slot, op.index, op.depth, b.refs[op.refs],
                        scheme::childNumber(op.index), paths);
        break;
      case PlanOp::kKeep:
        if (h.step) ++h.step->protectedLeaves;
        break;
      case PlanOp::kSettle:
        settleNode(h, slot, false, true);
        break;
      case PlanOp::kCollapse:
        settleNode(h, slot, true, true);
        break;
      case PlanOp::kPlane: {
        const std::uint64_t blk = (slot - h.nRoots()) >> 3;
        if (blk < h.planes.size()) h.planes[blk] = static_cast<std::uint32_t>(op.index);
        break;
      }
    }
  }
}

// Whether the applier may apply root near[j]'s plan (the next in root order) while the others
// still plan: the apply changes root near[j] and its face neighbours only (Erase rule,
// visibility.cpp), so none of those may be a root a thread reads or will read, i.e. all of them
// must be planned (their `done` flags). The neighbours before j in h.near are applied already
// (roots are applied in order), so only those after it are looked at: laterNeighbours. And the
// pool and the planes must not be reallocated under the others' reads, so the plan's refines must
// fit their capacity (fitsCapacity).
//
// Session 16 waited instead for the whole prefix of h.near up to near[j]'s last neighbour to be
// planned. With thread 0 planning the roots after the split (planAndApply), the applier's last
// roots, whose neighbours lie there, then waited for the applier's own last plans: the applier
// applied most of its roots after it had planned its last.
struct LaterNeighbours {
  std::array<std::size_t, 4> at{};  // positions in h.near
  int count = 0;
};
// Computed once per root: the check is repeated while near[j] waits for a neighbour, and binary
// searches at each check were ~5 % of the applying thread's time on the box (perf, session 12).
// A neighbour with a smaller id than near[j] lies before j (h.near is ascending).
LaterNeighbours laterNeighbours(const HierarchyState& h, std::size_t j) {
  const std::uint32_t r = h.near[j];
  LaterNeighbours out;
  for (const Adjacency::Entry& e : h.adj.faces[r]) {
    if (e.tet == kNoTet || e.tet < r) continue;
    const auto first = h.near.begin() + static_cast<std::ptrdiff_t>(j + 1);
    const auto it = std::lower_bound(first, h.near.end(), e.tet);
    if (it != h.near.end() && *it == e.tet) {
      out.at[static_cast<std::size_t>(out.count++)] = static_cast<std::size_t>(it - h.near.begin());
    }
  }
  return out;
}
// The test oracle of laterNeighbours (a plain search): whether a face neighbour of root near[j]
// lies at `position` or beyond in h.near.
bool heldBackSlow(const HierarchyState& h, std::size_t j, std::size_t position) {
  for (const Adjacency::Entry& e : h.adj.faces[h.near[j]]) {
    if (e.tet == kNoTet) continue;
    const auto it = std::find(h.near.begin(), h.near.end(), e.tet);
    if (it != h.near.end() && static_cast<std::size_t>(it - h.near.begin()) >= position) {
      return true;
    }
  }
  return false;
}
// With the test hook on: laterNeighbours against heldBackSlow for every root and position of the
// step.
void checkEarlyBars(const HierarchyState& h) {
  std::uint64_t mismatches = 0;
  for (std::size_t j = 0; j < h.near.size(); ++j) {
    const LaterNeighbours later = laterNeighbours(h, j);
    for (std::size_t position = j + 1; position <= h.near.size(); ++position) {
      bool held = false;
      for (int k = 0; k < later.count; ++k) held = held || later.at[k] >= position;
      mismatches += held != heldBackSlow(h, j, position);
    }
  }
  gEarlyBarChecks.fetch_add(h.near.size(), std::memory_order_relaxed);
  gEarlyBarMismatches.fetch_add(mismatches, std::memory_order_relaxed);
}
bool fitsCapacity(const HierarchyState& h, const RootPlan& rp) {
  return h.pool.size() + 8 * rp.refines <= h.pool.capacity() &&
         h.planes.size() + rp.refines <= h.planes.capacity();
}

// Takes the next roots of one of a step's ranges of the near list, [front, back), as [lo, hi):
// from the front (the range's owner) or from the back (a thread whose own range is empty). The
// near list is in ascending root ids, which are spatially coherent on the meshes the simulator
// uses (a grid's cells, TetGen's order), so a range is a region of the mesh. The roots go in
// shrinking chunks (1/8 of what is left per thread, at least 1): each take moves the word between
// the cores (about 0.2-0.5 us each on the dev VM), and the box's 2 ms step has ~700 near roots.
// Returns false when none is left.
bool takeRoots(std::atomic<std::uint64_t>& range, bool front, int threads, std::size_t& lo,
               std::size_t& hi) {
  std::uint64_t cur = range.load(std::memory_order_relaxed);
  for (;;) {
    const std::uint64_t f = cur >> 32, b = cur & 0xFFFFFFFFu;
    if (f >= b) return false;
    const std::uint64_t c = std::max<std::uint64_t>(1, (b - f) / (8 * std::uint64_t(threads)));
    const std::uint64_t next = front ? ((f + c) << 32 | b) : (f << 32 | (b - c));
    if (range.compare_exchange_weak(cur, next, std::memory_order_relaxed)) {
      lo = static_cast<std::size_t>(front ? f : b - c);
      hi = static_cast<std::size_t>(front ? f + c : b);
      return true;
    }
  }
}

// What a step's walk did: the nodes it visited, and the most in one root.
struct Walked {
  std::uint64_t visited = 0;
  std::uint64_t largestRoot = 0;
};

// A step's work (ErosionParallel::lastWork) for walkParallel's choice: the visited nodes a
// second thread could take off thread 0, less the erased and refined ones (changes: applied
// serially either way, and planned then applied each costs more than the serial walk's change).
// A second thread can take at most half, and nothing of the largest root's: roots are not split
// (on the femur one root holds 95 % of a step's nodes).
std::uint64_t stepWork(std::uint64_t visited, std::uint64_t largestRoot, std::uint64_t changes) {
  const std::uint64_t share = std::min(visited - largestRoot, visited / 2);
  return share > changes ? share - changes : 0;
}

// The work (stepWork) from which the next step is walked in parallel: the threshold, or 3/4 of
// it after a parallel step (hysteresis: a path whose work hovers about the threshold does not
// flap between the two, each switch costs a wake-up or a cold cache).
std::uint64_t workBar(bool inParallel) {
  const std::uint64_t minWork = gParallelMinWork.load(std::memory_order_relaxed);
  return inParallel ? minWork - minWork / 4 : minWork;
}

// Where thread 0's range starts in this step's near list (planAndApply): at the last step's
// split root (the roots the workers planned then, from the front, go to them again), else at 2/5
// of the list (the workers also apply theirs: they plan fewer).
std::size_t splitPosition(const HierarchyState& h, std::uint32_t splitRoot) {
  if (splitRoot == ~0u) return h.near.size() * 2 / 5;
  return static_cast<std::size_t>(std::lower_bound(h.near.begin(), h.near.end(), splitRoot) -
                                  h.near.begin());
}

// Root r's walk (the serial walk's loop body in erosion.cpp, walkFrontier): planned into `buf`
// in plan mode, applied at once otherwise.
template <bool kPlan>
void walkRoot(FrontierWalk<EraseOnContact, kPlan>& walk, HierarchyState& h,
              const CapsuleQuery& tool, const SweepSkip& skip, std::uint32_t r, PlanBuffer* buf) {
  if (walk.rootSeparated(r)) return;  // nothing this step can change (the plane skip)
  const auto p = h.rootPoints(r);
  if (skip.mode == SweepSkip::Mode::kHalfSpace && skip.skips(p)) return;
  ++walk.visited;
  const Classification cls = classifyRoot(h, tool, p);
  if (cls == Classification::kOutside) return;
  if constexpr (kPlan) buf->virt.clear();
  LazyRefs lr;
  lr.own = rootRefs(h, r);
  walk.visit(cls, r, r, 0, 0, p, lr);
}

// A plain step on params.threads threads: the roots near the tool are planned in parallel
// (read-only; the workers take them from the front of h.near, thread 0 from the split on, and
// each then what is left of the other's) and applied in the order of h.near, so the state is byte
// for byte that of the serial walk whatever the thread count or the timing
// (tests/core/test_parallel_erosion.cpp, test_apply14_worker_plans.cpp). Worker 1 (kApplier)
// applies the plans as they complete, between its own roots and after it has taken its last, up to
// thread 0's first plan; thread 0 applies the rest after the join. So on 2 threads each thread
// applies its own plans, on the nodes its walk has just read, and the next step's walk finds them
// in its own cache. Session 14's order (thread 0 applied every plan, the workers' while they
// planned) made the worker's walk fetch its nodes from the other core: it cost twice thread 0's,
// and 2 threads were slower than 1 on the session-15/16 VM (box: 2.14 against 2.33 real-time
// factor; now 2.50).
Walked planAndApply(HierarchyState& h, const CapsuleQuery& tool, const SweepSkip& skip,
                    bool planes) {
  const int n = h.params.threads;
  ErosionParallel& par = h.parallel;
  if (!par.pool || par.pool->size() != n) {
    par.pool.reset();
    par.pool = std::make_unique<ErosionThreads>(n);
  }
  if (!par.scratch) par.scratch = std::make_unique<ErosionScratch>();
  ErosionScratch& sc = *par.scratch;
  sc.buffers.resize(static_cast<std::size_t>(n));
  const bool shrink = gShrinkPlanBuffers.load(std::memory_order_relaxed);
  for (PlanBuffer& b : sc.buffers) {
    b.ops.clear();
    b.refs.clear();
    if (shrink) {
      b.ops.shrink_to_fit();
      b.refs.shrink_to_fit();
    }
    b.visited = 0;
    b.largestRoot = 0;
    b.changes = 0;
    b.refines = 0;
  }
  sc.roots.assign(h.near.size(), RootPlan{});
  const std::size_t nearSize = h.near.size();
  if (sc.doneSize < nearSize) {
    sc.done = std::make_unique<std::atomic<std::uint8_t>[]>(nearSize);
    sc.doneSize = nearSize;
  }
  for (std::size_t i = 0; i < nearSize; ++i) sc.done[i].store(0, std::memory_order_relaxed);
  sc.guard.stop.store(false, std::memory_order_relaxed);
  sc.guard.reading.store(false, std::memory_order_relaxed);
  sc.failed.store(false, std::memory_order_relaxed);
  // The applier (kApplier, a worker) reads the other workers' buffers while they still plan.
  for (std::size_t t = 0; t < sc.buffers.size(); ++t) {
    sc.buffers[t].guard = static_cast<int>(t) > kApplier ? &sc.guard : nullptr;
  }
  const bool checkBars = gCheckEarlyBar.load(std::memory_order_relaxed);
  if (checkBars) checkEarlyBars(h);
  // Two ranges of the near list: the workers plan [0, split) from the front while thread 0 plans
  // [split, n) from its front, and each then takes what is left of the other's from the back. The
  // split is where the last step's workers stopped (splitPosition), so each thread plans the
  // region it planned before. Thread 0 plans the roots just after the split first: the face
  // neighbours of the applier's last roots, which their applies wait for (laterNeighbours).
  const std::size_t split = splitPosition(h, par.splitRoot);
  const bool tailFirst = gTailFirst.load(std::memory_order_relaxed);  // test hook
  std::atomic<bool> tailPlanned{false};
  std::atomic<std::uint64_t> range{std::uint64_t{split}};                  // [0, split)
  std::atomic<std::uint64_t> tail{std::uint64_t{split} << 32 | nearSize};  // [split, n)
  EraseOnContact strategy;
  // Early apply: the applier applies the plans in root order while the others still plan, up to
  // thread 0's first. Roots [0, applied) are applied. stopped: no more early applies this step
  // (capacity, a worker's buffer grew, or a worker failed).
  std::size_t applied = 0;
  std::size_t appliedWorkers = 0;  // of them, workers' plans
  std::size_t ownApplied = 0;      // roots applied by the thread that planned them
  LaterNeighbours later;           // of root `applied`, when `laterKnown`
  bool laterKnown = false;
  bool stopped = false;
  std::size_t earlyLeft = gEarlyApplyLimit.load(std::memory_order_relaxed);
  // Returns false when root `applied` must wait for more plans. Run by the applier alone, which
  // stops at thread 0's first plan: thread 0 appends to its buffer until it has planned its last
  // root, and applies its plans itself after the join.
  const auto applyEarly = [&h, &sc, &applied, &appliedWorkers, &ownApplied, &later, &laterKnown,
                           &stopped, &earlyLeft, nearSize, checkBars]() {
    while (applied < nearSize && !stopped) {
      if (earlyLeft == 0) {
        stopped = true;
        break;
      }
      if (!sc.done[applied].load(std::memory_order_acquire)) return false;
      if (sc.roots[applied].buffer == 0) {
        stopped = true;  // thread 0's plan: it and the rest are applied after the join
        break;
      }
      if (!laterKnown) {
        later = laterNeighbours(h, applied);
        laterKnown = true;
      }
      // Root near[applied] and its face neighbours (what its apply changes) are planned: no
      // thread reads them any more.
      std::size_t last = applied;  // the last of them
      for (int k = 0; k < later.count; ++k) {
        if (!sc.done[later.at[k]].load(std::memory_order_acquire)) return false;
        last = std::max(last, later.at[k]);
      }
      if (checkBars) {
        // Whether session 16's rule (every root up to the last neighbour planned) would wait.
        for (std::size_t q = applied + 1; q < last; ++q) {
          if (!sc.done[q].load(std::memory_order_acquire)) {
            gAheadApplies.fetch_add(1, std::memory_order_relaxed);
            break;
          }
        }
      }
      const RootPlan& rp = sc.roots[applied];
      if (!fitsCapacity(h, rp)) {
        stopped = true;
        break;
      }
      const bool other = rp.buffer != kApplier;  // another worker's buffer, maybe still growing
      if (other) {
        sc.guard.reading.store(true);
        if (sc.guard.stop.load()) {
          sc.guard.reading.store(false);
          stopped = true;
          break;
        }
      }
      applyPlan(h, h.near[applied], sc.buffers[static_cast<std::size_t>(rp.buffer)], rp, sc.vbase);
      if (other) sc.guard.reading.store(false, std::memory_order_release);
      appliedWorkers += rp.buffer != 0;
      ownApplied += rp.buffer == kApplier;
      ++applied;
      laterKnown = false;
      --earlyLeft;
    }
    return true;
  };
  const std::function<void(int)> job = [&h, &tool, &skip, &sc, &range, &tail, &strategy, planes,
                                        &applyEarly, &applied, &stopped, tailFirst, &tailPlanned,
                                        nearSize, prewake = par.lastWork >= workBar(true),
                                        &pool = *par.pool, threads = n](int t) {
    PlanBuffer& buf = sc.buffers[static_cast<std::size_t>(t)];
    FrontierWalk<EraseOnContact, true> walk(h, tool, strategy, skip, &buf, planes);
    // Plans the roots taken from `rg` (its front: ascending; its back: descending).
    const auto planFrom = [&](std::atomic<std::uint64_t>& rg, bool front) {
      std::size_t lo = 0, hi = 0;
      while (takeRoots(rg, front, threads, lo, hi)) {
        for (std::size_t k = lo; k < hi; ++k) {
          const std::size_t i = front ? k : hi - 1 - (k - lo);
          RootPlan& rp = sc.roots[i];
          rp.buffer = t;
          rp.begin = buf.ops.size();
          const std::uint64_t v0 = walk.visited, refines0 = buf.refines;
          walkRoot(walk, h, tool, skip, h.near[i], &buf);
          buf.largestRoot = std::max(buf.largestRoot, walk.visited - v0);
          rp.end = buf.ops.size();
          rp.refines = buf.refines - refines0;
          sc.done[i].store(1, std::memory_order_release);
          if (t == kApplier) applyEarly();
        }
      }
    };
    try {
      if (tailFirst && t != 0) {
        // Test hook: the workers start when thread 0 has planned its range.
        while (!tailPlanned.load(std::memory_order_acquire) &&
               !sc.failed.load(std::memory_order_acquire)) {
          std::this_thread::yield();
        }
        planFrom(range, true);
      } else if (tailFirst) {
        // Thread 0 then leaves the workers' range to them (it takes what is left of it after
        // 100 ms: a worker that never joins leaves its work to thread 0, as always).
        planFrom(tail, true);
        tailPlanned.store(true, std::memory_order_release);
        const auto since = std::chrono::steady_clock::now();
        for (std::uint64_t cur = range.load(); (cur >> 32) < (cur & 0xFFFFFFFFu);
             cur = range.load()) {
          if (std::chrono::steady_clock::now() - since > std::chrono::milliseconds(100)) break;
          std::this_thread::yield();
        }
        planFrom(range, false);
      } else {
        planFrom(t == 0 ? tail : range, true);
        planFrom(t == 0 ? range : tail, false);
      }
    } catch (...) {
      sc.failed.store(true, std::memory_order_release);
      throw;
    }
    buf.visited = walk.visited;
    // Nothing left to take: the workers finish their last roots now and would then sleep
    // through thread 0's apply after the join (kWakeSpin); when this step was likely not the
    // last parallel one (the last step's work, walkParallel), they spin for the next step's
    // job instead (a VM's wake-up takes 50-100 us).
    if (t == 0 && prewake) pool.prewake();
    if (t != kApplier) return;
    // The applier: apply the plans as they finish, up to thread 0's first. A planner that
    // has lost its core (a loaded machine) holds back every root after its own: after
    // kDoneSpin without a plan to apply, the rest waits for thread 0's apply after the join.
    auto since = std::chrono::steady_clock::now();
    std::size_t last = applied;
    for (int i = 0; applied < nearSize && !stopped && !applyEarly(); ++i) {
      if (sc.failed.load(std::memory_order_acquire)) break;
      cpuRelax();
      if ((i & 15) != 15) continue;
      const auto now = std::chrono::steady_clock::now();
      if (applied != last) {
        last = applied;
        since = now;
      } else if (now - since > ErosionThreads::kDoneSpin) {
        break;
      }
    }
  };
  par.pool->run(job);
  gEarlyApplied.fetch_add(applied, std::memory_order_relaxed);
  gEarlyAppliedWorkers.fetch_add(appliedWorkers, std::memory_order_relaxed);
  if (sc.guard.stop.load(std::memory_order_relaxed)) gGuardStops.fetch_add(1);
  Walked w;
  std::size_t left = 0;  // ops not applied yet
  for (const PlanBuffer& b : sc.buffers) {
    w.visited += b.visited;
    w.largestRoot = std::max(w.largestRoot, b.largestRoot);
  }
  for (std::size_t i = applied; i < h.near.size(); ++i) left += sc.roots[i].end - sc.roots[i].begin;
  // The workers are idle now; the next step's plan follows this apply pass. Waking them while
  // the last kPrewakeOps ops are applied hides their wake-up behind it.
  bool prewoken = false;
  // Wake the workers only when the next step is likely parallel too (walkParallel; the plan's
  // refines and takes stand in for the refined and erased nodes, which the apply pass counts: a
  // take erases one node or more, so this may wake them for a serial step, never the reverse).
  std::uint64_t changes = 0;
  for (const PlanBuffer& b : sc.buffers) changes += b.changes;
  const bool wake = stepWork(w.visited, w.largestRoot, changes) >= workBar(true);
  for (std::size_t i = applied; i < h.near.size(); ++i) {
    const RootPlan& rp = sc.roots[i];
    if (!prewoken && wake && left <= kPrewakeOps) {
      par.pool->prewake();
      prewoken = true;
    }
    applyPlan(h, h.near[i], sc.buffers[static_cast<std::size_t>(rp.buffer)], rp, sc.vbase);
    ownApplied += rp.buffer == 0;
    left -= rp.end - rp.begin;
  }
  // The next step's split: the root after as many as the workers planned in this step (each
  // thread takes what is left of the other's range, so the two ran out of roots together).
  std::size_t workers = 0, workersTail = 0;
  for (std::size_t i = 0; i < nearSize; ++i) {
    workers += sc.roots[i].buffer != 0;
    workersTail += i >= split && sc.roots[i].buffer != 0;
  }
  par.splitRoot = workers < nearSize ? h.near[workers] : h.near.back() + 1;
  gOwnApplied.fetch_add(ownApplied, std::memory_order_relaxed);
  gWorkersTail.fetch_add(workersTail, std::memory_order_relaxed);
  gParallelRoots.fetch_add(nearSize, std::memory_order_relaxed);
  gParallelSteps.fetch_add(1, std::memory_order_relaxed);
  return w;
}

// The serial walk (erosion.cpp, walkFrontier) of the near roots.
Walked walkSerial(HierarchyState& h, const CapsuleQuery& tool, const SweepSkip& skip, bool planes) {
  EraseOnContact strategy;
  FrontierWalk<EraseOnContact> walk(h, tool, strategy, skip, nullptr, planes);
  Walked w;
  for (const std::uint32_t r : h.near) {
    const std::uint64_t v0 = walk.visited;
    walkRoot(walk, h, tool, skip, r, nullptr);
    w.largestRoot = std::max(w.largestRoot, walk.visited - v0);
  }
  w.visited = walk.visited;
  return w;
}

}  // namespace

void walkParallel(HierarchyState& h, const CapsuleQuery& tool, const SweepSkip& skip, bool planes) {
  ErosionParallel& par = h.parallel;
  par.inParallel = h.near.size() >= gParallelMinRoots.load(std::memory_order_relaxed) &&
                   par.lastWork >= workBar(par.inParallel);
  const std::uint64_t changes0 = h.step ? h.step->erasedNodes + h.step->refinedNodes : 0;
  const Walked w =
      par.inParallel ? planAndApply(h, tool, skip, planes) : walkSerial(h, tool, skip, planes);
  const std::uint64_t changes = h.step ? h.step->erasedNodes + h.step->refinedNodes - changes0 : 0;
  par.lastWork = stepWork(w.visited, w.largestRoot, changes);
  gLastWork.store(par.lastWork, std::memory_order_relaxed);
  gWalkedSteps.fetch_add(1, std::memory_order_relaxed);
  if (h.step) h.step->visitedNodes += w.visited;
}

bool parallelPays(const HierarchyState& h) { return h.near.size() > 1; }
std::uint64_t setParallelMinWorkForTest(std::uint64_t work) {
  return gParallelMinWork.exchange(work);
}
std::uint64_t lastStepWorkForTest(std::uint64_t* walked) {
  if (walked) *walked = gWalkedSteps.load();
  return gLastWork.load();
}
std::size_t setParallelMinRootsForTest(std::size_t roots) {
  return gParallelMinRoots.exchange(roots);
}
std::uint64_t parallelStepsForTest() { return gParallelSteps.load(); }
std::size_t setEarlyApplyLimitForTest(std::size_t roots) {
  return gEarlyApplyLimit.exchange(roots);
}
std::uint64_t earlyAppliedRootsForTest(std::uint64_t* workers) {
  if (workers) *workers = gEarlyAppliedWorkers.load();
  return gEarlyApplied.load();
}
bool setShrinkPlanBuffersForTest(bool on) { return gShrinkPlanBuffers.exchange(on); }
std::uint64_t planBufferGrowStopsForTest() { return gGuardStops.load(); }
std::uint64_t ownAppliedRootsForTest(std::uint64_t* all, std::uint64_t* fromThread0) {
  if (all) *all = gParallelRoots.load();
  if (fromThread0) *fromThread0 = gWorkersTail.load();
  return gOwnApplied.load();
}
bool setEarlyBarCheckForTest(bool on) { return gCheckEarlyBar.exchange(on); }
std::uint64_t aheadAppliesForTest() { return gAheadApplies.load(); }
bool setTailFirstForTest(bool on) { return gTailFirst.exchange(on); }
std::uint64_t earlyBarMismatchesForTest(std::uint64_t* checked) {
  if (checked) *checked = gEarlyBarChecks.load();
  return gEarlyBarMismatches.load();
}

ErosionParallel::ErosionParallel() = default;
ErosionParallel::ErosionParallel(const ErosionParallel& /*other*/) {}
ErosionParallel& ErosionParallel::operator=(const ErosionParallel& other) {
  if (this != &other) {
    pool.reset();
    scratch.reset();
  }
  return *this;
}
ErosionParallel::ErosionParallel(ErosionParallel&& other) noexcept = default;
ErosionParallel& ErosionParallel::operator=(ErosionParallel&& other) noexcept = default;
ErosionParallel::~ErosionParallel() = default;

}  // namespace tetdrill::core::hierarchy
