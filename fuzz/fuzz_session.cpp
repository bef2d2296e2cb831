// SPDX-License-Identifier: AGPL-3.0-or-later
// Session files (.tdsession: header line, JSON settings line, HierarchicalMesh::save bytes).
#include "fuzz_input.h"
#include "tetdrill/render/session.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tetdrill::fuzz::asFile(data, size, ".tdsession");
  return tetdrill::fuzz::expectOnlyOurErrors([&] { (void)tetdrill::render::loadSession(file); });
}
