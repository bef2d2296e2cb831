// SPDX-License-Identifier: AGPL-3.0-or-later
#include "cli_support.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string_view>
#include <system_error>

#include "tetdrill/core/error.h"
#include "tetdrill/core/file_names.h"
#include "tetdrill/core/hierarchical_mesh.h"

namespace tetdrill::cli {

namespace fs = std::filesystem;

double parseNumber(const std::string& text, const std::string& option) {
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0') {
    throw InputError(option + ": '" + text + "' is not a number");
  }
  if (!std::isfinite(v)) throw InputError(option + ": '" + text + "' is not a finite number");
  return v;
}

int parseThreads(const std::string& text, const std::string& option) {
  if (text == "auto") return core::autoErosionThreads();
  const char* begin = text.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0' || v != std::floor(v) || v < 1 || v > 64) {
    throw InputError(option + ": must be auto or an integer in 1..64, got '" + text + "'");
  }
  return static_cast<int>(v);
}

std::vector<double> parseList(const std::string& text, const std::string& option, char sep) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, sep)) out.push_back(parseNumber(item, option));
  if (!text.empty() && text.back() == sep)
    throw InputError(option + ": '" + text + "' ends with '" + std::string(1, sep) + "'");
  return out;
}

core::Vec3 parsePoint(const std::string& text, const std::string& option) {
  core::Vec3 p{};
  std::size_t start = 0;
  for (int k = 0; k < 3; ++k) {
    const std::size_t comma = text.find(',', start);
    const bool last = k == 2;
    if (last != (comma == std::string::npos)) {
      throw InputError(option + ": '" + text + "' is not X,Y,Z (three comma-separated numbers)");
    }
    p[k] = parseNumber(text.substr(start, last ? std::string::npos : comma - start), option);
    start = comma + 1;
  }
  return p;
}

fs::path checkOutput(const std::string& file, const std::string& option,
                     const std::vector<std::string>& suffixes) {
  const fs::path p(file);
  bool ok = false;
  for (const auto& s : suffixes) ok = ok || core::hasSuffix(p, s);
  if (!ok) {
    std::string list;  // ".vtu", ".vtp or .stl", ".nrrd, .nii or .nii.gz"
    for (std::size_t i = 0; i < suffixes.size(); ++i) {
      if (i > 0) list += i + 1 == suffixes.size() ? " or " : ", ";
      list += suffixes[i];
    }
    throw InputError(option + ": '" + file + "' must end in " + list);
  }
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw InputError(option + ": folder '" + dir.string() + "' does not exist");
  }
  return p;
}

void requireDistinct(const std::vector<fs::path>& outputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i)
    for (std::size_t j = i + 1; j < outputs.size(); ++j)
      if (!outputs[i].empty() && outputs[i] == outputs[j]) {
        throw InputError("output '" + outputs[i].string() + "' is given twice");
      }
}

fs::path StagedOutputs::stage(const fs::path& final) {
  files_.emplace_back(final);
  return files_.back().temp();
}

void StagedOutputs::writeText(const fs::path& final, const std::string& text) {
  std::ofstream out(stage(final), std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) throw InputError(final.string() + ": cannot write");
}

void StagedOutputs::commit() {
  for (core::StagedFile& f : files_) f.commit();
  files_.clear();
}

namespace {

/// Library parameter names (at the start of a message) and the options that set them.
constexpr std::array<std::pair<std::string_view, std::string_view>, 13> kOptionOf{{
    {"device spec: ", "--device: "},
    {"profile folder: ", "--profiles: "},
    {"hapticHz: ", "--haptic-hz: "},
    {"durationS: ", "--duration: "},
    {"image size: ", "--size: "},
    {"threshold: ", "--threshold: "},
    {"threshold ", "--threshold "},
    {"roiVoxels ", "--roi-voxels "},
    {"roi: ", "--roi: "},
    {"roi ", "--roi "},
    {"isotropicSpacing: ", "--spacing: "},
    {"minComponentVolume ", "--min-volume "},
    {"targetTriangles: ", "--target-triangles: "},
}};

/// Library phrases (anywhere in a message or note) and how this program says them.
constexpr std::array<std::pair<std::string_view, std::string_view>, 1> kPhraseOf{{
    {"(another can be chosen by its Series Instance UID)", "(choose another with --series)"},
}};

}  // namespace

std::string cliWording(const std::string& message) {
  std::string out = message;
  for (const auto& [library, option] : kOptionOf) {
    if (out.rfind(library, 0) == 0) {
      out = std::string(option) + out.substr(library.size());
      break;
    }
  }
  for (const auto& [library, phrase] : kPhraseOf) {
    if (const auto at = out.find(library); at != std::string::npos) {
      out.replace(at, library.size(), phrase);
    }
  }
  return out;
}

void withCliWording(const std::function<void()>& work) {
  try {
    work();
  } catch (const InputError& e) {
    const std::string translated = cliWording(e.what());
    if (translated == e.what()) throw;
    throw InputError(translated);
  }
}

}  // namespace tetdrill::cli
