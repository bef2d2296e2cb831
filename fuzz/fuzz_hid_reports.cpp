// SPDX-License-Identifier: AGPL-3.0-or-later
// HID: input report parsing for every shipped profile, and force encoding (the bytes also give a
// force vector). The first byte picks the profile; the rest is a stream of reports, each prefixed
// with its length byte.
#include <cstring>
#include <vector>

#include "fuzz_input.h"
#include "tetdrill/haptics/hid.h"

namespace {
const std::vector<tetdrill::haptics::DeviceProfile>& profiles() {
  static const auto p = tetdrill::haptics::loadDeviceProfiles(TETDRILL_PROFILES_DIR);
  return p;
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace tetdrill::haptics;
  if (size < 1 || profiles().empty()) return 0;
  const DeviceProfile& prof = profiles()[data[0] % profiles().size()];
  SixDofState state;
  std::size_t i = 1;
  while (i < size) {
    const std::size_t len = std::min<std::size_t>(data[i], size - i - 1);
    (void)parseSixDofReport(std::span<const std::uint8_t>(data + i + 1, len), prof, state);
    const Vec3 d = deflection(state, prof);
    (void)encodeAxesForce(prof, d);
    (void)encodePidConstantForce(prof, d);
    i += len + 1;
  }
  if (size >= 25) {  // raw doubles as a force: NaN, inf, huge
    Vec3 f;
    std::memcpy(f.data(), data + 1, 24);
    (void)encodeAxesForce(prof, f);
    (void)encodePidConstantForce(prof, f);
  }
  return 0;
}
