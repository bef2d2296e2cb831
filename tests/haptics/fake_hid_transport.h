// SPDX-License-Identifier: AGPL-3.0-or-later
// The HID transport the HID-device and pedal tests share: it replays recorded reports, records
// what is written, and a test can unplug and re-plug the device or make opening it fail.
#pragma once
#include <algorithm>
#include <cstdint>
#include <deque>
#include <memory>
#include <utility>
#include <vector>

#include "tetdrill/haptics/hid.h"

namespace tetdrill::haptics {

class FakeHidTransport final : public HidTransport {
 public:
  using Bytes = std::vector<std::uint8_t>;
  /// What the test and the fake device share (the test keeps it; the device reads it live).
  struct Shared {
    std::deque<Bytes> reports;  ///< read one by one; none left: a read returns 0
    std::vector<Bytes> written;
    bool plugged = true;  ///< false: nothing enumerates, opens, reads or writes
    bool refuseOpen = false;
    int opens = 0;
  };
  /// `device` is the one that can be opened; `other` enumerates before it and never opens.
  FakeHidTransport(Shared& s, HidDeviceInfo device,
                   HidDeviceInfo other = {0x1234, 0x9999, "/dev/other", "other"})
      : s_(s), device_(std::move(device)), other_(std::move(other)) {}
  std::vector<HidDeviceInfo> enumerate() override {
    if (!s_.plugged) return {};
    return {other_, device_};
  }
  std::unique_ptr<HidConnection> open(const HidDeviceInfo& info) override {
    if (!s_.plugged || s_.refuseOpen || info.path != device_.path) return nullptr;
    ++s_.opens;
    return std::make_unique<Conn>(s_);
  }

 private:
  class Conn final : public HidConnection {
   public:
    explicit Conn(Shared& s) : s_(s) {}
    int read(std::uint8_t* buf, std::size_t size, int) override {
      if (!s_.plugged) return -1;
      if (s_.reports.empty()) return 0;
      const Bytes b = s_.reports.front();
      s_.reports.pop_front();
      std::copy(b.begin(), b.end(), buf);
      return static_cast<int>(std::min(size, b.size()));
    }
    int write(const std::uint8_t* buf, std::size_t size) override {
      if (!s_.plugged) return -1;
      s_.written.emplace_back(buf, buf + size);
      return static_cast<int>(size);
    }

   private:
    Shared& s_;
  };
  Shared& s_;
  HidDeviceInfo device_, other_;
};

}  // namespace tetdrill::haptics
