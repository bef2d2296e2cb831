// SPDX-License-Identifier: AGPL-3.0-or-later
// Atomic file output, the one way every module writes a file: write a temporary file in the
// destination's folder, rename it over the destination only when writing succeeded, so no
// half-written file is ever seen. Temporary names are `.tetdrill-tmp-PID-N.NAME` (NAME: the full
// destination file name, so writers that choose the format by extension, such as .nii.gz, agree).
#pragma once
#include <filesystem>
#include <functional>
#include <system_error>

namespace tetdrill::core {

/// A temporary file beside `final`, renamed onto it by commit() and removed by the destructor when
/// commit() was not reached (or failed). Not copyable; one per output.
class StagedFile {
 public:
  /// Picks the temporary name; creates nothing. Throws InputError when `final` has no file name or
  /// its folder does not exist ("FILE: folder DIR does not exist").
  explicit StagedFile(std::filesystem::path final);
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  StagedFile(StagedFile&& other) noexcept;
  StagedFile& operator=(StagedFile&&) = delete;
  ~StagedFile();

  /// Where to write (unique per process and call: threads may stage into the same folder).
  [[nodiscard]] const std::filesystem::path& temp() const { return temp_; }
  /// The destination.
  [[nodiscard]] const std::filesystem::path& final() const { return final_; }
  /// Renames temp() onto final(). Returns the error instead of throwing (the temporary is then
  /// removed); the caller words the message. After discard() it fails (no such file).
  std::error_code tryCommit() noexcept;
  /// Renames temp() onto final(); throws InputError "FILE: cannot write (REASON)" on failure.
  void commit();
  /// Removes the temporary file now (nothing happens when it does not exist).
  void discard() noexcept;

 private:
  std::filesystem::path final_;
  std::filesystem::path temp_;
  bool done_ = false;  ///< committed or discarded: the temporary is no longer ours
  bool committed_ = false;
};

/// Calls write(tempPath), then renames tempPath to `file`. On any exception (or rename failure)
/// the temporary file is removed and the error is rethrown (rename failure -> InputError).
/// The destination's folder must exist (InputError otherwise).
void writeAtomically(const std::filesystem::path& file,
                     const std::function<void(const std::filesystem::path&)>& write);

}  // namespace tetdrill::core
