// SPDX-License-Identifier: AGPL-3.0-or-later
// Session recordings (core::readRecording, the `.tdrec` line format).
#include "fuzz_input.h"
#include "tetdrill/core/recording.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tetdrill::fuzz::asFile(data, size, ".tdrec");
  return tetdrill::fuzz::expectOnlyOurErrors([&] { (void)tetdrill::core::readRecording(file); });
}
