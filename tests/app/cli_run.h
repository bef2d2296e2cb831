// SPDX-License-Identifier: AGPL-3.0-or-later
// Runs the built `tetdrill` CLI (TETDRILL_CLI_EXE) for the CLI test files of
// tetdrill_structures_cli_tests: exit code and stderr (kept in DIR/stderr.txt).
#pragma once
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace tetdrill::test {

struct CliRun {
  int code = -1;  ///< -1: killed by a signal
  std::string err;
};

inline CliRun run(const std::string& args, const std::filesystem::path& dir) {
  const std::filesystem::path errFile = dir / "stderr.txt";
  const std::string cmd = std::string("\"") + TETDRILL_CLI_EXE + "\" " + args + " >/dev/null 2>\"" +
                          errFile.string() + "\"";
  const int status = std::system(cmd.c_str());
  CliRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(errFile);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}

}  // namespace tetdrill::test
