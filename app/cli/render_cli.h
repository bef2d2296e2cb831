// SPDX-License-Identifier: AGPL-3.0-or-later
// The picture options shared by `tetdrill render`, `compare` and `report`: --size and --backend,
// parsed with the errors in the options' names.
#pragma once
#include <string>

#include "tetdrill/render/offscreen.h"

namespace tetdrill::cli {

/// --size WIDTHxHEIGHT: InputError "--size: 'TEXT' is not WIDTHxHEIGHT (e.g. 1024x768)".
void parseSize(const std::string& text, int& w, int& h);

/// --backend NAME (render::parseRenderBackend): InputError "--backend: why".
render::RenderBackend parseBackend(const std::string& name);

}  // namespace tetdrill::cli
