// SPDX-License-Identifier: AGPL-3.0-or-later
// CT files ending in .mha (the checks run are described in fuzz_ct_file.h).
#include "fuzz_ct_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return tetdrill::fuzz::fuzzCtFile(data, size, ".mha");
}
