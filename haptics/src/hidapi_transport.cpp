// SPDX-License-Identifier: AGPL-3.0-or-later
// The only file that calls hidapi (STYLE.md: one interface per third-party library).
#include <hidapi.h>

#include <atomic>

#include "tetdrill/core/error.h"
#include "tetdrill/haptics/hid.h"

namespace tetdrill::haptics {
namespace {

std::string narrow(const wchar_t* w) {
  std::string s;
  if (w == nullptr) return s;
  for (; *w != 0; ++w) s.push_back(*w < 128 ? static_cast<char>(*w) : '?');
  return s;
}

class HidapiConnection final : public HidConnection {
 public:
  explicit HidapiConnection(hid_device* d) : dev_(d) {}
  ~HidapiConnection() override { hid_close(dev_); }
  int read(std::uint8_t* buf, std::size_t size, int timeoutMs) override {
    return hid_read_timeout(dev_, buf, size, timeoutMs);
  }
  int write(const std::uint8_t* buf, std::size_t size) override {
    return hid_write(dev_, buf, size);
  }

 private:
  hid_device* dev_;
};

class HidapiTransport final : public HidTransport {
 public:
  HidapiTransport() {
    if (hid_init() != 0) throw ProcessingError("hidapi: hid_init failed");
  }
  // hid_exit is left to process exit: another transport may still be using the library.
  std::vector<HidDeviceInfo> enumerate() override {
    std::vector<HidDeviceInfo> out;
    hid_device_info* list = hid_enumerate(0, 0);
    for (hid_device_info* p = list; p != nullptr; p = p->next) {
      HidDeviceInfo info;
      info.vid = p->vendor_id;
      info.pid = p->product_id;
      info.path = p->path != nullptr ? p->path : "";
      info.product = narrow(p->product_string);
      out.push_back(std::move(info));
    }
    hid_free_enumeration(list);
    return out;
  }
  std::unique_ptr<HidConnection> open(const HidDeviceInfo& info) override {
    hid_device* d = hid_open_path(info.path.c_str());
    if (d == nullptr) return nullptr;
    return std::make_unique<HidapiConnection>(d);
  }
};

}  // namespace

std::unique_ptr<HidTransport> makeHidapiTransport() { return std::make_unique<HidapiTransport>(); }

}  // namespace tetdrill::haptics
