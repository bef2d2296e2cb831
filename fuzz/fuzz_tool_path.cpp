// SPDX-License-Identifier: AGPL-3.0-or-later
// Tool-path CSV (core::readToolPathCsv) and what is made of it (sweepCapsules).
#include "fuzz_input.h"
#include "tetdrill/core/tool_path.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tetdrill::fuzz::asFile(data, size, ".csv");
  return tetdrill::fuzz::expectOnlyOurErrors([&] {
    const auto path = tetdrill::core::readToolPathCsv(file.string());
    (void)tetdrill::core::sweepCapsules(path, 1.0, 0.5);
  });
}
