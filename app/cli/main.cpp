// SPDX-License-Identifier: AGPL-3.0-or-later
// `tetdrill`: the headless command line. Errors are caught here once and turned into one line on
// stderr and an exit code: 2 bad input, 3 processing failure, 4 unexpected internal error.
#include <exception>
#include <iostream>

#include "commands.h"
#include "tetdrill/core/error.h"
#include "tetdrill/versions.h"

namespace {

void printVersion() {
  std::cout << "tetdrill " << tetdrill::kVersion << "\n"
            << "  VTK " << tetdrill::kVtkVersion << "\n"
            << "  ITK " << tetdrill::kItkVersion << "\n"
            << "  Qt " << tetdrill::kQtVersion << "\n"
            << "  TetGen " << tetdrill::kTetGenVersion << "\n"
            << "  hidapi " << tetdrill::kHidapiVersion << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"TetDrill: surgical bone drilling on tetrahedral meshes (headless command line)",
               "tetdrill"};
  app.require_subcommand(0, 1);
  bool version = false;
  app.add_flag("--version", version, "Print the version of TetDrill and of its libraries");
  tetdrill::cli::addDrillCommand(app);
  tetdrill::cli::addCtCommands(app);
  tetdrill::cli::addSimulateCommand(app);
  tetdrill::cli::addRenderCommand(app);
  tetdrill::cli::addReplayCommand(app);
  tetdrill::cli::addReportCommand(app);
  tetdrill::cli::addCompareCommand(app);
  try {
    app.parse(argc, argv);
    if (version) {
      printVersion();
      return 0;
    }
    if (app.get_subcommands().empty()) {
      std::cout << app.help();
      return 0;
    }
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const tetdrill::InputError& e) {
    std::cerr << "tetdrill: error: " << e.what() << "\n";
    return 2;
  } catch (const tetdrill::Error& e) {
    std::cerr << "tetdrill: error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "tetdrill: internal error: " << e.what() << "\n";
    return 4;
  }
  return 0;
}
