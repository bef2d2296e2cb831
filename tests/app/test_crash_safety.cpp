// SPDX-License-Identifier: AGPL-3.0-or-later
// Crash safety (issue 14): a process SIGKILLed while it writes a file leaves the previous file
// intact. Every writer goes through core::StagedFile (a temporary beside the target, renamed
// over it); the test hook TETDRILL_TEST_SLOW_WRITE=MS makes the process announce on stderr that
// the temporary is complete and wait before the rename, and the test kills it right then: the
// worst moment (a writer that wrote the target in place would be half done, and one that does
// not use StagedFile never announces, so the test fails on the wait).
// Cases: tetdrill-gui autosave and export (need an X display: skipped without one), and the CLI's
// `tetdrill drill -o` (no display).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "gui_test_support.h"
#include "require_display.h"
#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/render/offscreen.h"
#include "tetdrill/render/session.h"

namespace tetdrill {
namespace {

namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::path(TETDRILL_TEST_OUTPUT) / "crash_safety" / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The temporaries StagedFile left in `dir` (`.tetdrill-tmp-PID-N.NAME`) for target `name`.
std::vector<fs::path> leftTemporaries(const fs::path& dir, const std::string& name) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(".tetdrill-tmp-", 0) == 0 && f.size() > name.size() &&
        f.compare(f.size() - name.size(), name.size(), name) == 0) {
      out.push_back(e.path());
    }
  }
  return out;
}

/// Runs `command` (a shell command line; the last one exec'ed, so the pid is the program's) with
/// TETDRILL_TEST_SLOW_WRITE set, waits until its stderr (in `log`) says that `target` is staged,
/// then SIGKILLs it. Returns "" when the kill landed there, otherwise what went wrong.
std::string killWhenStaged(const std::string& command, const fs::path& target,
                           const fs::path& log) {
  const std::string line = "exec " + command + " > " + log.string() + " 2>&1";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::setenv("TETDRILL_TEST_SLOW_WRITE", "60000", 1);
    ::execl("/bin/sh", "sh", "-c", line.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  if (pid < 0) return "fork failed";
  const std::string marker = "tetdrill: test: " + target.string() + " staged";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(240);
  bool staged = false;
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (slurp(log).find(marker) != std::string::npos) {
      staged = true;
      break;
    }
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      return "the process ended before staging " + target.string() + ": " + slurp(log);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  if (!staged) return "no staging of " + target.string() + " within 240 s: " + slurp(log);
  if (!WIFSIGNALED(status) || WTERMSIG(status) != SIGKILL) return "not killed: " + slurp(log);
  return "";
}

/// The checks after a kill: the target still holds exactly `before` and reads back; the
/// temporary the killed process left is complete and differs from it (the kill landed after the
/// new content was written, so the old one survived because of the rename alone).
void expectIntactAfterKill(const fs::path& target, const std::string& before) {
  ASSERT_TRUE(fs::exists(target));
  EXPECT_EQ(slurp(target), before) << target << " changed although the writer was killed";
  const auto temps = leftTemporaries(target.parent_path(), target.filename().string());
  ASSERT_EQ(temps.size(), 1u) << "expected the killed writer's one temporary";
  EXPECT_NE(slurp(temps[0]), before) << "the killed writer had nothing new to write";
}

double vtuVolume(const fs::path& vtu) { return core::totalVolume(io::readTetMesh(vtu)); }

TEST(CrashSafety, CliDrillKilledBeforeRenameKeepsThePreviousOutput) {
  const fs::path dir = freshDir("cli");
  const fs::path out = dir / "drilled.vtu";
  const std::string exe = TETDRILL_CLI_EXE;
  // First output: one hole.
  const std::string first = exe + " drill --mesh cube12 --at 0,0,5 --radius 2 --dmax 3 -o " +
                            out.string() + " > " + (dir / "first.log").string() + " 2>&1";
  ASSERT_EQ(std::system(first.c_str()), 0) << slurp(dir / "first.log");
  const std::string before = slurp(out);
  const double volumeBefore = vtuVolume(out);
  EXPECT_LT(volumeBefore, 1000.0 - 1.0);
  // Second, deeper hole into the same file: killed between writing and renaming.
  const std::string err =
      killWhenStaged(exe + " drill --mesh cube12 --at 0,0,3 --radius 3 --dmax 3 -o " + out.string(),
                     out, dir / "killed.log");
  ASSERT_EQ(err, "");
  expectIntactAfterKill(out, before);
  EXPECT_NEAR(vtuVolume(out), volumeBefore, 1e-9 * volumeBefore);
  // What the killed run had staged is the deeper hole, complete: reading it works.
  const auto temps = leftTemporaries(dir, out.filename().string());
  ASSERT_EQ(temps.size(), 1u);
  fs::copy_file(temps[0], dir / "staged.vtu");
  EXPECT_LT(vtuVolume(dir / "staged.vtu"), volumeBefore - 1.0);
}

#ifdef TETDRILL_GUI_EXE

/// The command line of tetdrill-gui with its settings/data/runtime folders under `dir` (as
/// test::runGuiIn sets them).
std::string guiCommand(const fs::path& dir, const std::string& args) {
  fs::create_directories(dir / "config");
  fs::create_directories(dir / "runtime");
  fs::permissions(dir / "runtime", fs::perms::owner_all);
  return "env XDG_CONFIG_HOME=" + (dir / "config").string() +
         " XDG_DATA_HOME=" + (dir / "config").string() +
         " XDG_RUNTIME_DIR=" + (dir / "runtime").string() + " QT_QPA_PLATFORM=xcb " +
         TETDRILL_GUI_EXE + " " + args;
}

/// Where the GUI autosaves with XDG_DATA_HOME=dir/config (QStandardPaths::AppDataLocation).
fs::path autosaveFile(const fs::path& dir) {
  return dir / "config" / "TetDrill" / "tetdrill-gui" / "autosave.tdsession";
}

// Two strokes across the top face of the 10 mm cube (z = +5 mm), 1 to 1.5 mm deep.
constexpr const char* kStrokeA = "t,x,y,z\n0,-3.5,-3.5,4.5\n1,0,0,4\n";
constexpr const char* kStrokeB = "t,x,y,z\n0,3.5,-3.5,4.5\n1,3.5,3.5,4\n";

TEST(CrashSafety, GuiKilledDuringAutosaveKeepsThePreviousAutosave) {
  REQUIRE_DISPLAY();
  const fs::path dir = freshDir("gui_autosave");
  std::ofstream(dir / "a.csv") << kStrokeA;
  std::ofstream(dir / "b.csv") << kStrokeB;
  const fs::path autosave = autosaveFile(dir);
  // Stroke A, autosaved normally.
  auto r = test::runGuiIn(
      dir, TETDRILL_GUI_EXE,
      "cube12 --size 800x600 --drill " + (dir / "a.csv").string() + " --autosave-now --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  ASSERT_TRUE(fs::exists(autosave)) << r.output;
  const std::string before = slurp(autosave);
  const render::Session saved = render::loadSession(autosave);
  const double removedA = saved.mesh.initialVolumeMm3() - saved.mesh.remainingVolumeMm3();
  EXPECT_GT(removedA, 1.0);
  // The user goes on from the autosave with stroke B; the autosave of B is killed mid-write.
  const std::string err =
      killWhenStaged(guiCommand(dir, autosave.string() + " --size 800x600 --drill " +
                                         (dir / "b.csv").string() + " --autosave-now --quit"),
                     autosave, dir / "killed.log");
  ASSERT_EQ(err, "");
  expectIntactAfterKill(autosave, before);
  // Reopening loses at most the last stroke: the autosave is stroke A exactly.
  const render::Session reopened = render::loadSession(autosave);
  EXPECT_EQ(reopened.erodedCapsules.size(), saved.erodedCapsules.size());
  EXPECT_NEAR(reopened.mesh.remainingVolumeMm3(), saved.mesh.remainingVolumeMm3(), 1e-9);
  // The killed run's staged autosave was complete and held strokes A and B.
  const auto temps = leftTemporaries(autosave.parent_path(), autosave.filename().string());
  ASSERT_EQ(temps.size(), 1u);
  fs::copy_file(temps[0], dir / "staged.tdsession");
  const render::Session staged = render::loadSession(dir / "staged.tdsession");
  EXPECT_GT(staged.erodedCapsules.size(), saved.erodedCapsules.size());
  EXPECT_LT(staged.mesh.remainingVolumeMm3(), saved.mesh.remainingVolumeMm3() - 1.0);
  // And the GUI opens the surviving autosave.
  r = test::runGuiIn(
      dir, TETDRILL_GUI_EXE,
      autosave.string() + " --export " + (dir / "reopened.vtu").string() + " --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NEAR(vtuVolume(dir / "reopened.vtu"), saved.mesh.remainingVolumeMm3(),
              1e-6 * saved.mesh.remainingVolumeMm3());
}

TEST(CrashSafety, GuiKilledDuringExportKeepsThePreviousExport) {
  REQUIRE_DISPLAY();
  const fs::path dir = freshDir("gui_export");
  std::ofstream(dir / "a.csv") << kStrokeA;
  std::ofstream(dir / "b.csv") << kStrokeB;
  const fs::path target = dir / "export.vtu";
  auto r = test::runGuiIn(dir, TETDRILL_GUI_EXE,
                          "cube12 --size 800x600 --drill " + (dir / "a.csv").string() +
                              " --export " + target.string() + " --quit");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  const std::string before = slurp(target);
  const double volumeBefore = vtuVolume(target);
  const std::string err =
      killWhenStaged(guiCommand(dir, "cube12 --size 800x600 --drill " + (dir / "b.csv").string() +
                                         " --export " + target.string() + " --quit"),
                     target, dir / "killed.log");
  ASSERT_EQ(err, "");
  expectIntactAfterKill(target, before);
  EXPECT_NEAR(vtuVolume(target), volumeBefore, 1e-9 * volumeBefore);
}

#endif  // TETDRILL_GUI_EXE

}  // namespace
}  // namespace tetdrill
