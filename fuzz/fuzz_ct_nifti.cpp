// SPDX-License-Identifier: AGPL-3.0-or-later
// CT file reader for .nii files (io::loadCt: our header checks, then ITK). Volumes are capped at
// 2^22 voxels so that a header announcing a huge (valid) image is refused, not allocated.
#include "fuzz_input.h"
#include "tetdrill/io/ct_volume.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tetdrill::fuzz::asFile(data, size, ".nii");
  tetdrill::io::LoadOptions options;
  options.maxVoxels = std::uint64_t{1} << 22;
  return tetdrill::fuzz::expectOnlyOurErrors([&] { (void)tetdrill::io::loadCt(file, options); });
}
