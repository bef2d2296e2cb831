// SPDX-License-Identifier: AGPL-3.0-or-later
// Allocation counter of the haptics test binary: global operator new is replaced
// (alloc_counter.cpp) to count allocations per thread, so a test can prove the haptic loop
// allocates nothing.
#pragma once
#include <cstdint>

namespace tetdrill::haptics::testing {
/// Allocations made so far by the calling thread.
std::uint64_t threadAllocations();
}  // namespace tetdrill::haptics::testing
