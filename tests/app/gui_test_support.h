// SPDX-License-Identifier: AGPL-3.0-or-later
// Shared by the tetdrill-gui tests: running the program as a subprocess with its settings,
// autosave and runtime folder inside the test output, and the one QApplication of an in-process
// test executable.
#pragma once
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tetdrill::test {

/// A finished tetdrill-gui run.
struct GuiRun {
  int exitCode = -1;  ///< -1: killed by a signal (a crash)
  std::string output;
};

/// Runs `exe args` with XDG folders under `out` (created), output captured in out/last_run.log.
inline GuiRun runGuiIn(const std::filesystem::path& out, const std::string& exe,
                       const std::string& args) {
  const std::filesystem::path log = out / "last_run.log";
  const std::filesystem::path config = out / "config";
  const std::filesystem::path runtime = out / "runtime";
  std::filesystem::create_directories(config);
  std::filesystem::create_directories(runtime);
  ::chmod(runtime.c_str(), 0700);
  const std::string cmd = "XDG_CONFIG_HOME=" + config.string() +
                          " XDG_DATA_HOME=" + config.string() +
                          " XDG_RUNTIME_DIR=" + runtime.string() + " QT_QPA_PLATFORM=xcb " + exe +
                          " " + args + " > " + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  GuiRun r;
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  r.output = ss.str();
  return r;
}

/// Reads "key": number from a JSON line printed by --report (-1 when the key is missing).
inline double jsonNumber(const std::string& text, const std::string& key) {
  const auto at = text.find("\"" + key + "\":");
  if (at == std::string::npos) return -1.0;
  return std::stod(text.substr(at + key.size() + 3));
}

/// out/name with any earlier file of that name removed (out is created).
inline std::filesystem::path freshPath(const std::filesystem::path& out, const std::string& name) {
  std::filesystem::create_directories(out);
  const std::filesystem::path p = out / name;
  std::filesystem::remove(p);
  return p;
}

/// Points Qt's settings, data and runtime folders into `out` and selects xcb (VTK draws into a
/// native X11 window), before the in-process QApplication is made.
inline void prepareInProcessQt(const std::filesystem::path& out) {
  std::filesystem::create_directories(out / "runtime");
  std::filesystem::permissions(out / "runtime", std::filesystem::perms::owner_all);
  ::setenv("XDG_CONFIG_HOME", (out / "config").c_str(), 1);
  ::setenv("XDG_DATA_HOME", (out / "config").c_str(), 1);
  ::setenv("XDG_RUNTIME_DIR", (out / "runtime").c_str(), 1);
  ::setenv("QT_QPA_PLATFORM", "xcb", 1);
}

}  // namespace tetdrill::test
