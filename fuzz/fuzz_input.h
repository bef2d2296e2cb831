// SPDX-License-Identifier: AGPL-3.0-or-later
// Shared by the libFuzzer harnesses: the input bytes as a file with the extension the loader
// dispatches on (our loaders take paths), and the rule that bad input may only ever end in
// tetdrill::Error (InputError/ProcessingError); anything else (a crash, a leak, a sanitizer
// report, another exception, a hang) is a finding.
#pragma once
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "tetdrill/core/error.h"

namespace tetdrill::fuzz {

/// Writes the input to <tmp>/tetdrill-fuzz-<pid>/input<suffix> and returns that path.
inline std::filesystem::path asFile(const std::uint8_t* data, std::size_t size,
                                    const std::string& suffix) {
  static const std::filesystem::path dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    auto d = std::filesystem::path(tmp != nullptr ? tmp : "/tmp") /
             ("tetdrill-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto file = dir / ("input" + suffix);
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return file;
}

/// Runs `load`; our own errors are the expected outcome of bad input, anything else aborts.
template <typename F>
int expectOnlyOurErrors(F&& load) {
  try {
    load();
  } catch (const tetdrill::Error&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: escaped exception (not tetdrill::Error): %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace tetdrill::fuzz
