// SPDX-License-Identifier: AGPL-3.0-or-later
// Scripted-device CSV (haptics::readDeviceCsv), replayed through ScriptedDevice::poll.
#include "fuzz_input.h"
#include "tetdrill/haptics/device.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tetdrill::fuzz::asFile(data, size, ".csv");
  return tetdrill::fuzz::expectOnlyOurErrors([&] {
    tetdrill::haptics::ScriptedDevice dev(file.string());
    tetdrill::haptics::DeviceSample s;
    const double d = dev.duration();
    for (int i = 0; i <= 20; ++i) (void)dev.poll(d * i / 20.0, s);
  });
}
