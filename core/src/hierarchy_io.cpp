// SPDX-License-Identifier: AGPL-3.0-or-later
// Save/load of a session (HierarchicalMesh::save/load): the root mesh, the parameters and the
// node pool; load() re-validates everything it reads.
#include <cstring>
#include <istream>
#include <ostream>
#include <string>

#include "hierarchy_state.h"
#include "visibility_check.h"

namespace tetdrill::core {

using hierarchy::isInternal;
using hierarchy::kBlockMask;
using hierarchy::kErased;
using hierarchy::kInternal;
using hierarchy::kMayShow;
using hierarchy::kVisMask;
using hierarchy::unitsAt;

namespace {

// Session format (little-endian, the host's layout): magic "TDRLSESS", u32 version, i32 dMax,
// f64 aMin, i32 treeTableDepth, then arrays as u64 count + raw elements: points (f64), tets
// (4 x u32), density (f32), material (i32), node pool (u32 states), free blocks (u32). load()
// re-validates the mesh, the tree structure and the visible bits (visibility_check.h) and
// recomputes the live volume counters.
// Version 2 (a carved hierarchy, whose initial volume is not the roots' volume) appends one f64:
// the initial volume in mm^3. Every other hierarchy is still written as version 1, byte for byte
// as before; load() reads both.
constexpr char kMagic[8] = {'T', 'D', 'R', 'L', 'S', 'E', 'S', 'S'};
constexpr std::uint32_t kVersion = 1;
constexpr std::uint32_t kVersionInitialVolume = 2;

// The roots' volume, summed in the order HierarchyState::init() sums it (so equal to the bit).
double rootsVolume(const hierarchy::HierarchyState& m) {
  double v = 0.0;
  for (const double r : m.rootVolume) v += r;
  return v;
}

template <class T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T, class A>
void putVec(std::ostream& out, const std::vector<T, A>& v) {
  put<std::uint64_t>(out, v.size());
  if (!v.empty()) {
    out.write(reinterpret_cast<const char*>(v.data()),
              static_cast<std::streamsize>(v.size() * sizeof(T)));
  }
}

struct Reader {
  std::istream& in;
  std::string what;
  template <class T>
  T get() {
    T v{};
    if (!in.read(reinterpret_cast<char*>(&v), sizeof(T))) fail("truncated");
    return v;
  }
  template <class T, class Vector = std::vector<T>>
  Vector getVec(std::uint64_t maxCount) {
    const auto n = get<std::uint64_t>();
    if (n > maxCount) fail("corrupt (array too long)");
    Vector v;
    // Read in chunks so that a corrupt length cannot allocate more than the stream holds.
    constexpr std::uint64_t kChunk = 1 << 20;
    for (std::uint64_t done = 0; done < n;) {
      const std::uint64_t k = std::min(kChunk, n - done);
      v.resize(static_cast<std::size_t>(done + k));
      if (!in.read(reinterpret_cast<char*>(v.data() + done),
                   static_cast<std::streamsize>(k * sizeof(T)))) {
        fail("truncated");
      }
      done += k;
    }
    return v;
  }
  [[noreturn]] void fail(const std::string& msg) const { throw InputError(what + ": " + msg); }
};

}  // namespace

void HierarchicalMesh::save(std::ostream& out) const {
  const hierarchy::HierarchyState& m = *impl_;
  const bool carved = m.initialVolume != rootsVolume(m);
  out.write(kMagic, sizeof(kMagic));
  put(out, carved ? kVersionInitialVolume : kVersion);
  put<std::int32_t>(out, m.params.dMax);
  put<double>(out, m.params.aMin);
  put<std::int32_t>(out, m.params.treeTableDepth);
  putVec(out, m.mesh.points);
  putVec(out, m.mesh.tets);
  putVec(out, m.mesh.density);
  putVec(out, m.mesh.material);
  putVec(out, m.pool);
  putVec(out, m.freeBlocks);
  if (carved) put<double>(out, m.initialVolume);
}

HierarchicalMesh HierarchicalMesh::load(std::istream& in, const char* what) {
  Reader rd{in, what ? what : "session"};
  char magic[8];
  if (!in.read(magic, sizeof(magic)) || std::memcmp(magic, kMagic, sizeof(magic)) != 0) {
    rd.fail("not a TetDrill session");
  }
  const auto version = rd.get<std::uint32_t>();
  if (version != kVersion && version != kVersionInitialVolume) {
    rd.fail("unsupported session version");
  }
  ErosionParams params;
  params.dMax = rd.get<std::int32_t>();
  params.aMin = rd.get<double>();
  params.treeTableDepth = rd.get<std::int32_t>();
  constexpr std::uint64_t kMax = std::uint64_t{1} << 40;
  TetMesh mesh;
  mesh.points = rd.getVec<double>(kMax);
  mesh.tets = rd.getVec<std::array<std::uint32_t, 4>>(kMax);
  mesh.density = rd.getVec<float>(kMax);
  mesh.material = rd.getVec<std::int32_t>(kMax);
  hierarchy::StateVector pool = rd.getVec<std::uint32_t, hierarchy::StateVector>(kMax);
  std::vector<std::uint32_t> freeBlocks = rd.getVec<std::uint32_t>(kMax);
  HierarchicalMesh h = [&]() {
    try {
      return HierarchicalMesh(std::move(mesh), params);
    } catch (const InputError& e) {
      rd.fail(std::string("corrupt (") + e.what() + ")");
    }
  }();
  hierarchy::HierarchyState& m = *h.impl_;
  const std::uint64_t n = m.nRoots();
  if (pool.size() < n || (pool.size() - n) % 8 != 0) rd.fail("corrupt (node pool size)");
  const std::uint64_t nBlocks = (pool.size() - n) / 8;
  // Every block is used exactly once: by one internal node or by the free list.
  std::vector<std::uint8_t> used(nBlocks, 0);
  for (std::uint32_t b : freeBlocks) {
    if (b >= nBlocks || used[b]) rd.fail("corrupt (free list)");
    used[b] = 1;
  }
  m.pool = std::move(pool);
  m.freeBlocks = std::move(freeBlocks);
  // Walk every hierarchy from its root (iteratively, depth bounded by dMax).
  struct Item {
    std::uint64_t slot;
    int depth;
  };
  std::vector<Item> stack;
  for (std::uint32_t r = 0; r < n; ++r) {
    std::uint64_t units = 0;
    stack.push_back({r, 0});
    while (!stack.empty()) {
      const Item it = stack.back();
      stack.pop_back();
      const std::uint32_t s = m.pool[it.slot];
      if (!isInternal(s)) {
        if (s & ~(kVisMask | kErased)) rd.fail("corrupt (node state)");
        if (!(s & kErased)) units += unitsAt(it.depth);
        continue;
      }
      const std::uint32_t b = s & kBlockMask;
      if ((s & ~(kInternal | kMayShow | kBlockMask)) || b >= nBlocks || used[b] ||
          it.depth >= params.dMax) {
        rd.fail("corrupt (node tree)");
      }
      used[b] = 1;
      for (int c = 7; c >= 0; --c) stack.push_back({n + 8 * std::uint64_t{b} + c, it.depth + 1});
    }
    m.liveUnits[r] = units;
  }
  for (std::uint8_t u : used) {
    if (!u) rd.fail("corrupt (unreferenced nodes)");
  }
  if (version == kVersionInitialVolume) {
    // The carved volume: positive and at most the roots' volume (carving only erases).
    const double v = rd.get<double>();
    const double roots = rootsVolume(m);
    if (!(v > 0.0) || !(v <= roots * (1.0 + 1e-9))) rd.fail("corrupt (initial volume)");
    m.initialVolume = v;
  }
  // The visible bits must follow from the tree: the erosion relies on them being exact.
  std::string why;
  if (!hierarchy::visibleBitsConsistent(m, &why)) rd.fail("corrupt (" + why + ")");
  return h;
}

}  // namespace tetdrill::core
