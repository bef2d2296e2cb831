// SPDX-License-Identifier: AGPL-3.0-or-later
// Legacy VTK unstructured grid (.vtk) reader: io::readTetMesh.
#include "fuzz_input.h"
#include "tetdrill/io/mesh_files.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = tetdrill::fuzz::asFile(data, size, ".vtk");
  return tetdrill::fuzz::expectOnlyOurErrors([&] { (void)tetdrill::io::readTetMesh(file); });
}
