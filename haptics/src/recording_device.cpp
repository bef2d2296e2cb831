// SPDX-License-Identifier: AGPL-3.0-or-later
#include <chrono>
#include <cstdio>
#include <fstream>

#include "tetdrill/core/error.h"
#include "tetdrill/haptics/device.h"

namespace tetdrill::haptics {

RecordingDevice::RecordingDevice(std::unique_ptr<Device> inner, std::string csvPath)
    : inner_(std::move(inner)), path_(std::move(csvPath)), ring_(1u << 16) {}

RecordingDevice::~RecordingDevice() {
  if (started_) {
    stopWriter_.store(true);
    if (writer_.joinable()) writer_.join();
    staged_.reset();  // not stopped properly: leave nothing half-written
  }
}

bool RecordingDevice::poll(double t, DeviceSample& out) {
  if (havePending_) {  // the previous sample got no force: record it with zero force
    if (!ring_.push(pending_)) dropped_.fetch_add(1, std::memory_order_relaxed);
    havePending_ = false;
  }
  const bool ok = inner_->poll(t, out);
  if (ok) {
    pending_ = Row{out, {}, true};
    havePending_ = true;
  }
  return ok;
}

void RecordingDevice::sendForce(double t, const Vec3& forceN) {
  inner_->sendForce(t, forceN);
  if (havePending_) {
    pending_.force = forceN;
    if (!ring_.push(pending_)) dropped_.fetch_add(1, std::memory_order_relaxed);
    havePending_ = false;
  }
}

void RecordingDevice::start() {
  inner_->start();
  if (started_) return;
  try {
    staged_.emplace(path_);
  } catch (const InputError&) {
    throw InputError(path_ + ": cannot write the recording");
  }
  {
    std::ofstream probe(staged_->temp(), std::ios::trunc);
    if (!probe) {
      staged_.reset();
      throw InputError(path_ + ": cannot write the recording");
    }
  }
  started_ = true;
  stopWriter_.store(false);
  writer_ = std::thread([this] { writerLoop(); });
}

void RecordingDevice::writerLoop() {
  std::FILE* f = std::fopen(staged_->temp().c_str(), "w");
  if (f == nullptr) {
    writeFailed_.store(true);
    return;
  }
  std::fprintf(f, "t,x,y,z,dx,dy,dz,buttons,fx,fy,fz\n");
  Row r;
  for (;;) {
    const bool stopping = stopWriter_.load(std::memory_order_acquire);
    bool any = false;
    while (ring_.pop(r)) {
      any = true;
      const auto& s = r.s;
      if (std::fprintf(f, "%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f,%u,%.6f,%.6f,%.6f\n", s.t,
                       s.position[0], s.position[1], s.position[2], s.axis[0], s.axis[1], s.axis[2],
                       s.buttons, r.force[0], r.force[1], r.force[2]) < 0) {
        writeFailed_.store(true);
      }
      written_.fetch_add(1, std::memory_order_relaxed);
    }
    if (stopping) break;
    if (!any) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (std::fclose(f) != 0) writeFailed_.store(true);
}

void RecordingDevice::stop() {
  inner_->stop();
  if (!started_) return;
  if (havePending_) {
    if (!ring_.push(pending_)) dropped_.fetch_add(1);
    havePending_ = false;
  }
  stopWriter_.store(true, std::memory_order_release);
  if (writer_.joinable()) writer_.join();
  started_ = false;
  if (writeFailed_.load()) {
    staged_.reset();
    throw InputError(path_ + ": writing the recording failed");
  }
  const std::error_code ec = staged_->tryCommit();  // removes the temporary when it fails
  staged_.reset();
  if (ec) throw InputError(path_ + ": cannot write the recording");
}

}  // namespace tetdrill::haptics
