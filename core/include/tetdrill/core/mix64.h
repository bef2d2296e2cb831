// SPDX-License-Identifier: AGPL-3.0-or-later
// A 64-bit integer mixer for hash tables and fingerprints.
#pragma once
#include <cstdint>

namespace tetdrill::core {

/// splitmix64's finaliser: every input bit reaches every output bit (exact coordinates have
/// mostly zero low mantissa bits, and hash tables mask the low bits).
constexpr std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

}  // namespace tetdrill::core
