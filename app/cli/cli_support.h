// SPDX-License-Identifier: AGPL-3.0-or-later
// What every `tetdrill` subcommand needs (issue 15: one toolkit): number parsing that turns every
// problem into one InputError naming the option, output-path checks, outputs staged under
// temporary names and renamed together, and the translation of library wording (parameter names
// such as "device spec") into this program's option names (--device).
#pragma once
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/tet_mesh.h"

namespace tetdrill::cli {

/// The number in `text`. InputError "OPTION: 'TEXT' is not a number" (or "is not a finite number").
double parseNumber(const std::string& text, const std::string& option);

/// Numbers separated by `sep` ("1:2", "0,0,0,1,1,1"); an empty text gives none. InputError naming
/// the option for a non-number or a trailing separator.
/// Erosion threads: "auto" (core::autoErosionThreads) or an integer in 1..64. InputError naming
/// the option otherwise.
int parseThreads(const std::string& text, const std::string& option);

std::vector<double> parseList(const std::string& text, const std::string& option, char sep);

/// X,Y,Z (mm). InputError "OPTION: 'TEXT' is not X,Y,Z (three comma-separated numbers)".
core::Vec3 parsePoint(const std::string& text, const std::string& option);

/// `file` as an output of `option`: its name must end in one of `suffixes` (lower case, with the
/// dot: ".vtu", ".nii.gz"; compared ignoring case) and its folder must exist. InputError otherwise:
/// "OPTION: 'FILE' must end in .vtp or .stl", "OPTION: folder 'DIR' does not exist".
std::filesystem::path checkOutput(const std::string& file, const std::string& option,
                                  const std::vector<std::string>& suffixes);

/// InputError "output 'FILE' is given twice" when two non-empty outputs are the same path.
void requireDistinct(const std::vector<std::filesystem::path>& outputs);

/// Outputs written under temporary names in their folders (core::StagedFile), renamed together by
/// commit(); whatever was not committed is removed when this object goes, so a failure leaves no
/// output behind.
class StagedOutputs {
 public:
  /// The temporary to write instead of `final`.
  std::filesystem::path stage(const std::filesystem::path& final);
  /// Stages `final` and writes `text` to it; InputError "FILE: cannot write" on failure.
  void writeText(const std::filesystem::path& final, const std::string& text);
  /// Renames every staged file into place, in staging order (InputError when one cannot be).
  void commit();

 private:
  std::vector<core::StagedFile> files_;
};

/// Runs `work` and rewrites the message of an InputError it throws from library wording into this
/// program's: a message starting with a parameter name the libraries use ("device spec: ",
/// "profile folder: ", "hapticHz: ", "durationS: ") starts with its option instead ("--device: "…),
/// and library phrases that name a parameter say the option. Other errors pass unchanged.
void withCliWording(const std::function<void()>& work);

/// The message (or a library note) in this program's wording (what withCliWording does).
std::string cliWording(const std::string& message);

}  // namespace tetdrill::cli
