// SPDX-License-Identifier: AGPL-3.0-or-later
#include "render_cli.h"

#include <cstdio>

#include "tetdrill/core/error.h"

namespace tetdrill::cli {

void parseSize(const std::string& text, int& w, int& h) {
  char x = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X'))
    throw InputError("--size: '" + text + "' is not WIDTHxHEIGHT (e.g. 1024x768)");
}

render::RenderBackend parseBackend(const std::string& name) {
  try {
    return render::parseRenderBackend(name);
  } catch (const InputError& e) {
    throw InputError(std::string("--backend: ") + e.what());
  }
}

}  // namespace tetdrill::cli
