// SPDX-License-Identifier: AGPL-3.0-or-later
// Writes the seed of fuzz_session: the paper's cube with a small drilled hole (depth 3), saved
// by saveSession. Usage: make_session_seed FILE.tdsession
#include <cstdio>

#include "tetdrill/core/hierarchical_mesh.h"
#include "tetdrill/render/session.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_session_seed FILE.tdsession\n");
    return 2;
  }
  using namespace tetdrill;
  core::TetMesh m = core::makeCube12(10.0);
  core::validateAndOrient(m, "cube12");
  core::HierarchicalMesh mesh(std::move(m), core::ErosionParams{3});
  const core::Capsule hole{{0.5, 0.2, 6.0}, {0.5, 0.2, 3.0}, 1.5};
  (void)mesh.erode(hole);
  render::SessionSettings settings;
  settings.source = "cube12";
  render::saveSession(argv[1], mesh, settings, std::span<const core::Capsule>(&hole, 1));
  return 0;
}
