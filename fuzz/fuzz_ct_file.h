// SPDX-License-Identifier: AGPL-3.0-or-later
// The body of the CT harnesses (fuzz_ct_mha/nifti/nrrd.cpp), one per extension. Where the ITK found
// accepts clang (TETDRILL_FUZZ_WITH_ITK): io::loadCt, our header checks and then ITK, volumes
// capped at 2^22 voxels so that a header announcing a huge (valid) image is refused, not allocated.
// Elsewhere (Debian's ITK 5.2): our header and data-size checks alone
// (io/src/ct_header_checks.cpp), the code ITK does not cover for us.
#pragma once
#include <string>

#include "fuzz_input.h"
#if TETDRILL_FUZZ_WITH_ITK
#include "tetdrill/io/ct_volume.h"
#else
#include "ct_header_checks.h"
#endif

namespace tetdrill::fuzz {

inline int fuzzCtFile(const std::uint8_t* data, std::size_t size, const std::string& extension) {
  const auto file = asFile(data, size, extension);
#if TETDRILL_FUZZ_WITH_ITK
  tetdrill::io::LoadOptions options;
  options.maxVoxels = std::uint64_t{1} << 22;
  return expectOnlyOurErrors([&] { (void)tetdrill::io::loadCt(file, options); });
#else
  return expectOnlyOurErrors([&] { tetdrill::io::detail::checkCtHeader(file, extension); });
#endif
}

}  // namespace tetdrill::fuzz
