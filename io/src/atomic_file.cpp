// SPDX-License-Identifier: AGPL-3.0-or-later
#include "atomic_file.h"

#include <unistd.h>

#include <atomic>
#include <string>
#include <system_error>

#include "tetdrill/core/error.h"

namespace tetdrill::io::detail {

void writeAtomically(const std::filesystem::path& file,
                     const std::function<void(const std::filesystem::path&)>& write) {
  namespace fs = std::filesystem;
  if (file.empty() || !file.has_filename()) throw InputError("output file name is empty");
  const fs::path folder = file.has_parent_path() ? file.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(folder, ec)) {
    throw InputError(file.string() + ": folder " + folder.string() + " does not exist");
  }
  // Unique per process and call: several threads may write into the same folder. The full file
  // name is kept as the suffix so that writers choosing the format by extension (.nii.gz) agree.
  static std::atomic<unsigned> counter{0};
  const fs::path temp =
      folder / (".tmp" + std::to_string(::getpid()) + "_" + std::to_string(counter.fetch_add(1)) +
                "." + file.filename().string());
  try {
    write(temp);
    fs::rename(temp, file, ec);
    if (ec) throw InputError(file.string() + ": cannot write (" + ec.message() + ")");
  } catch (...) {
    fs::remove(temp, ec);
    throw;
  }
}

}  // namespace tetdrill::io::detail
