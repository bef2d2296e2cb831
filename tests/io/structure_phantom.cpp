// SPDX-License-Identifier: AGPL-3.0-or-later
#include "structure_phantom.h"

#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "phantoms.h"

namespace fs = std::filesystem;

namespace tetdrill::test {

namespace {
using P = TemporalBonePhantom;
bool inNerve(const core::Vec3& p) {
  return std::hypot(p[0] - P::kNerveX, p[1] - P::kNerveY) <= P::kNerveR && p[2] >= 3 && p[2] <= 22;
}
bool inSinus(const core::Vec3& p) {
  return std::hypot(p[1] - P::kSinusY, p[2] - P::kSinusZ) <= P::kSinusR && p[0] >= 3 && p[0] <= 27;
}
bool inBlock(const core::Vec3& p) {
  return p[0] >= 3 && p[0] <= 27 && p[1] >= 3 && p[1] <= 22 && p[2] >= 3 && p[2] <= 22;
}
}  // namespace

TemporalBonePhantom makeTemporalBonePhantom() {
  TemporalBonePhantom ph;
  io::ImageGrid g;
  g.size = {60, 50, 50};
  g.spacing = {0.5, 0.5, 0.5};
  g.origin = {0, 0, 0};
  ph.ct =
      makePhantom(g, [](const core::Vec3& p) { return inBlock(p) && !inNerve(p) && !inSinus(p); });
  static_cast<io::ImageGrid&>(ph.labels) = g;
  ph.labels.layers.assign(1, std::vector<std::int32_t>(g.numVoxels(), 0));
  for (std::size_t k = 0; k < g.size[2]; ++k)
    for (std::size_t j = 0; j < g.size[1]; ++j)
      for (std::size_t i = 0; i < g.size[0]; ++i) {
        const core::Vec3 p = g.toPhysical({double(i), double(j), double(k)});
        auto& v = ph.labels.layers[0][g.index(i, j, k)];
        if (inNerve(p)) v = 1;
        if (inSinus(p)) v = 2;
      }
  io::SegmentInfo nerve, sinus;
  nerve.label = 1;
  nerve.name = "facial_nerve";
  nerve.rgb = {230, 220, 70};
  nerve.hasColour = true;
  sinus.label = 2;
  sinus.name = "sigmoid_sinus";
  sinus.rgb = {0, 80, 230};
  sinus.hasColour = true;
  ph.labels.segments = {nerve, sinus};
  ph.labels.format = "Slicer segmentation";
  ph.labels.file = "phantom";
  return ph;
}

void writeSegNrrd(const io::LabelVolume& labels, const fs::path& file,
                  const std::vector<std::string>& extraHeader, bool withSegments) {
  std::ofstream out(file, std::ios::binary);
  out << "NRRD0004\n# written by the TetDrill tests\ntype: unsigned char\ndimension: 3\n"
      << "space: left-posterior-superior\n"
      << "sizes: " << labels.size[0] << " " << labels.size[1] << " " << labels.size[2] << "\n";
  out.precision(17);
  out << "space directions:";
  for (int c = 0; c < 3; ++c) {
    out << " (" << labels.direction[c] * labels.spacing[c] << ","
        << labels.direction[3 + c] * labels.spacing[c] << ","
        << labels.direction[6 + c] * labels.spacing[c] << ")";
  }
  out << "\nkinds: domain domain domain\nencoding: raw\nendian: little\n"
      << "space origin: (" << labels.origin[0] << "," << labels.origin[1] << "," << labels.origin[2]
      << ")\n";
  if (withSegments) {
    for (std::size_t n = 0; n < labels.segments.size(); ++n) {
      const auto& s = labels.segments[n];
      out << "Segment" << n << "_Color:=" << s.rgb[0] / 255.0 << " " << s.rgb[1] / 255.0 << " "
          << s.rgb[2] / 255.0 << "\n"
          << "Segment" << n << "_ID:=Segment_" << n + 1 << "\n"
          << "Segment" << n << "_LabelValue:=" << s.label << "\n"
          << "Segment" << n << "_Layer:=" << s.layer << "\n"
          << "Segment" << n << "_Name:=" << s.name << "\n";
    }
  }
  for (const auto& line : extraHeader) out << line << "\n";
  out << "\n";
  for (std::int32_t v : labels.layers[0]) out.put(static_cast<char>(v));
  if (!out) throw std::runtime_error("cannot write " + file.string());
}

double bruteDistanceToVoxels(const io::LabelVolume& labels, std::int32_t label,
                             const core::Vec3& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < labels.size[2]; ++k)
    for (std::size_t j = 0; j < labels.size[1]; ++j)
      for (std::size_t i = 0; i < labels.size[0]; ++i) {
        if (labels.layers[0][labels.index(i, j, k)] != label) continue;
        const core::Vec3 q = labels.toPhysical({double(i), double(j), double(k)});
        best = std::min(best, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
      }
  return best;
}

}  // namespace tetdrill::test
