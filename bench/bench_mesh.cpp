// SPDX-License-Identifier: AGPL-3.0-or-later
// bench_mesh: the Philips skull-base phantom (512x512x60 DICOM) to a VTU, with the default
// parameters of `tetdrill mesh`; prints one JSON object with the seconds of each stage and the
// peak memory (this process and the TetGen child). Never fails on timing.
// Usage: bench_mesh [DICOM_FOLDER] [OUT_FOLDER]
#include <sys/resource.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include <nlohmann/json.hpp>

#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/mesh_files.h"
#include "tetdrill/io/segmentation.h"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

int main(int argc, char** argv) {
  const fs::path input = argc > 1 ? fs::path(argv[1])
                                  : fs::path(TETDRILL_SHARED_DATA) / "ct" /
                                        "philips-head-phantom-skullbase" / "S2030_first60";
  const fs::path out = argc > 2 ? fs::path(argv[2]) : fs::temp_directory_path();
  const fs::path vtu = out / ("bench_mesh_" + std::to_string(::getpid()) + ".vtu");
  try {
    nlohmann::json j;
    nlohmann::json seconds;
    auto t = Clock::now();
    const auto lap = [&t] {
      const auto now = Clock::now();
      const double s = std::chrono::duration<double>(now - t).count();
      t = now;
      return s;
    };
    const auto start = Clock::now();
    const tetdrill::io::CtVolume ct = tetdrill::io::loadCt(input);
    seconds["load"] = lap();
    const tetdrill::io::LabelMap labels = tetdrill::io::segmentBone(ct);
    seconds["segmentation"] = lap();
    const tetdrill::io::MeshingResult r = tetdrill::io::meshBone(ct, labels);
    lap();
    for (const auto& st : r.stats.stages) seconds[st.stage] = st.seconds;
    tetdrill::io::writeTetMeshVtu(r.mesh, vtu);
    seconds["write"] = lap();
    j["total_seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
    fs::remove(vtu);
    rusage self{}, children{};
    getrusage(RUSAGE_SELF, &self);
    getrusage(RUSAGE_CHILDREN, &children);
    j["input"] = input.filename().string();
    j["size"] = ct.size;
    j["voxels"] = ct.numVoxels();
    j["bone_voxels"] = labels.boneVoxels;
    j["surface_triangles"] = r.stats.surfaceTriangles;
    j["tets"] = r.stats.tets;
    j["min_dihedral_deg"] = r.stats.minDihedralDeg;
    j["volume_mm3"] = r.stats.volumeMm3;
    j["seconds"] = seconds;
    j["peak_rss_mb"] = double(self.ru_maxrss) / 1024.0;
    j["peak_rss_tetgen_child_mb"] = double(children.ru_maxrss) / 1024.0;
    std::cout << j.dump(2) << std::endl;
  } catch (const std::exception& e) {
    std::cerr << "bench_mesh: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
