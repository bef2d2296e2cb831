// SPDX-License-Identifier: AGPL-3.0-or-later
// Closed smoothed surfaces of structures (through the bone surface extraction) and their VTP file
// with names and colours.
#include <vtkCellData.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>

#include "segment_voxels.h"
#include "tetdrill/core/atomic_file.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/structures.h"
#include "tetdrill/io/vtk_convert.h"
#include "vtk_errors.h"

namespace tetdrill::io {

core::SurfaceMesh structureSurface(const LabelVolume& labels, const SegmentInfo& segment,
                                   const MeshingParams& params) {
  const auto [lo, hi] = labels.voxelBox(segment);  // checks the layer and emptiness
  const auto& layer = labels.layers[static_cast<std::size_t>(segment.layer)];
  // A binary map of the structure on its box grown by 3 voxels (background beyond the map), so
  // that the level set closes.
  LabelMap mask;
  static_cast<ImageGrid&>(mask) = labels;
  std::array<long long, 3> start{};
  for (int a = 0; a < 3; ++a) {
    start[a] = lo[a] - 3;
    mask.size[a] = static_cast<std::size_t>(hi[a] - lo[a] + 7);
  }
  mask.origin = labels.toPhysical({double(start[0]), double(start[1]), double(start[2])});
  mask.labels.assign(mask.numVoxels(), 0);
  mask.hu.assign(mask.numVoxels(), 0.f);
  for (std::size_t k = 0; k < mask.size[2]; ++k)
    for (std::size_t j = 0; j < mask.size[1]; ++j)
      for (std::size_t i = 0; i < mask.size[0]; ++i) {
        const std::array<long long, 3> q = {start[0] + static_cast<long long>(i),
                                            start[1] + static_cast<long long>(j),
                                            start[2] + static_cast<long long>(k)};
        if (inSegment(labels, layer, q, segment.label)) {
          mask.labels[mask.index(i, j, k)] = 1;
          ++mask.boneVoxels;
        }
      }
  mask.components = 1;
  return extractBoneSurface(mask, params);
}

void writeStructureSurfaces(const std::vector<NamedSurface>& surfaces,
                            const std::filesystem::path& file) {
  core::SurfaceMesh all;
  std::vector<int> cellLabel;
  std::vector<std::array<std::uint8_t, 3>> cellRgb;
  for (const auto& s : surfaces) {
    const auto base = static_cast<std::uint32_t>(all.points.size() / 3);
    all.points.insert(all.points.end(), s.surface.points.begin(), s.surface.points.end());
    for (const auto& t : s.surface.triangles) {
      all.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
      all.rootId.push_back(0);
      cellLabel.push_back(s.segment.label);
      cellRgb.push_back(s.segment.rgb);
    }
  }
  auto poly = toPolyData(all);
  poly->GetCellData()->RemoveArray("root_id");
  auto label = vtkSmartPointer<vtkIntArray>::New();
  label->SetName("label");
  auto rgb = vtkSmartPointer<vtkUnsignedCharArray>::New();
  rgb->SetName("rgb");
  rgb->SetNumberOfComponents(3);
  for (std::size_t i = 0; i < cellLabel.size(); ++i) {
    label->InsertNextValue(cellLabel[i]);
    rgb->InsertNextTypedTuple(cellRgb[i].data());
  }
  poly->GetCellData()->AddArray(label);
  poly->GetCellData()->AddArray(rgb);
  poly->GetCellData()->SetActiveScalars("rgb");
  auto names = vtkSmartPointer<vtkStringArray>::New();
  names->SetName("structure_names");
  auto labels = vtkSmartPointer<vtkIntArray>::New();
  labels->SetName("structure_labels");
  auto colours = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colours->SetName("structure_rgb");
  colours->SetNumberOfComponents(3);
  for (const auto& s : surfaces) {
    names->InsertNextValue(s.segment.name);
    labels->InsertNextValue(s.segment.label);
    colours->InsertNextTypedTuple(s.segment.rgb.data());
  }
  auto frame = vtkSmartPointer<vtkStringArray>::New();
  frame->SetName("frame");
  frame->InsertNextValue("LPS");
  auto units = vtkSmartPointer<vtkStringArray>::New();
  units->SetName("units");
  units->InsertNextValue("mm");
  for (vtkAbstractArray* a :
       {static_cast<vtkAbstractArray*>(names), static_cast<vtkAbstractArray*>(labels),
        static_cast<vtkAbstractArray*>(colours), static_cast<vtkAbstractArray*>(frame),
        static_cast<vtkAbstractArray*>(units)}) {
    poly->GetFieldData()->AddArray(a);
  }
  core::writeAtomically(file, [&](const std::filesystem::path& temp) {
    auto writer = vtkSmartPointer<vtkXMLPolyDataWriter>::New();
    auto catcher = vtkSmartPointer<detail::VtkErrorCatcher>::New();
    catcher->watch(writer);
    writer->SetInputData(poly);
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    writer->SetHeaderTypeToUInt64();
    writer->SetFileName(temp.c_str());
    if (writer->Write() == 0 || catcher->failed()) {
      throw ProcessingError(file.string() + ": cannot write (" +
                            (catcher->failed() ? catcher->message() : "VTK writer failed") + ")");
    }
  });
}

}  // namespace tetdrill::io
