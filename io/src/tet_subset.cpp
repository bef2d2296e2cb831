// SPDX-License-Identifier: AGPL-3.0-or-later
// keptTets (tet_subset.h).
#include "tet_subset.h"

namespace tetdrill::io {

core::TetMesh keptTets(const core::TetMesh& mesh, const std::vector<std::uint8_t>& keep) {
  const std::size_t n = mesh.numTets();
  core::TetMesh kept;
  std::vector<std::uint32_t> remap(mesh.numPoints(), core::kNoTet);
  for (std::size_t t = 0; t < n; ++t) {
    if (!keep[t]) continue;
    std::array<std::uint32_t, 4> tet{};
    for (int k = 0; k < 4; ++k) {
      const std::uint32_t v = mesh.tets[t][k];
      if (remap[v] == core::kNoTet) {
        remap[v] = static_cast<std::uint32_t>(kept.numPoints());
        const core::Vec3 p = mesh.point(v);
        kept.points.insert(kept.points.end(), p.begin(), p.end());
      }
      tet[k] = remap[v];
    }
    kept.tets.push_back(tet);
    if (mesh.density.size() == n) kept.density.push_back(mesh.density[t]);
    if (mesh.material.size() == n) kept.material.push_back(mesh.material[t]);
  }
  return kept;
}

}  // namespace tetdrill::io
