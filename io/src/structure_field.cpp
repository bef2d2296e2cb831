// SPDX-License-Identifier: AGPL-3.0-or-later
// Signed distance fields of structures (ITK SignedMaurerDistanceMap on a padded box) and the
// files -> structures call of the commands.
#include <itkImage.h>
#include <itkSignedMaurerDistanceMapImageFilter.h>

#include <algorithm>
#include <cmath>

#include "itk_util.h"
#include "segment_voxels.h"
#include "tetdrill/core/error.h"
#include "tetdrill/io/structures.h"

namespace tetdrill::io {

std::shared_ptr<const core::DistanceField> structureDistanceField(
    const LabelVolume& labels, const SegmentInfo& segment, const DistanceFieldParams& params) {
  const auto [lo, hi] = labels.voxelBox(segment);  // checks the layer and emptiness
  const auto& layer = labels.layers[static_cast<std::size_t>(segment.layer)];
  // Padded box, possibly beyond the label map (background there).
  using Mask = itk::Image<unsigned char, 3>;
  using Field = itk::Image<float, 3>;
  ImageGrid box = labels;
  std::array<long long, 3> start{};
  for (int a = 0; a < 3; ++a) {
    const auto pad = static_cast<long long>(std::ceil(params.paddingMm / labels.spacing[a]));
    start[a] = lo[a] - pad;
    box.size[a] = static_cast<std::size_t>(hi[a] - lo[a] + 1 + 2 * pad);
  }
  box.origin = labels.toPhysical({double(start[0]), double(start[1]), double(start[2])});
  auto mask = Mask::New();
  detail::allocateLike(box, mask.GetPointer());
  unsigned char* m = mask->GetBufferPointer();
  for (std::size_t k = 0; k < box.size[2]; ++k)
    for (std::size_t j = 0; j < box.size[1]; ++j)
      for (std::size_t i = 0; i < box.size[0]; ++i) {
        const std::array<long long, 3> q = {start[0] + static_cast<long long>(i),
                                            start[1] + static_cast<long long>(j),
                                            start[2] + static_cast<long long>(k)};
        m[box.index(i, j, k)] = inSegment(labels, layer, q, segment.label) ? 1 : 0;
      }
  auto maurer = itk::SignedMaurerDistanceMapImageFilter<Mask, Field>::New();
  maurer->SetInput(mask);
  maurer->SetUseImageSpacing(true);
  maurer->SetSquaredDistance(false);
  maurer->SetInsideIsPositive(false);
  maurer->SetBackgroundValue(0);
  try {
    maurer->Update();
  } catch (const std::exception& e) {
    throw ProcessingError("distance map of '" + segment.name + "': " + detail::itkMessage(e));
  }
  const Field* f = maurer->GetOutput();
  std::vector<float> values(f->GetBufferPointer(), f->GetBufferPointer() + box.numVoxels());
  core::FieldGrid g;
  g.size = box.size;
  g.spacing = box.spacing;
  g.origin = box.origin;
  g.direction = box.direction;
  return std::make_shared<const core::DistanceField>(g, std::move(values));
}

std::vector<core::Structure> loadStructures(const StructureInputs& in,
                                            std::vector<std::string>* notes) {
  if (!(in.marginMm > 0.0) || !std::isfinite(in.marginMm)) {
    throw InputError("--margin: must be > 0 mm");
  }
  const LabelVolume labels = loadLabelVolume(in.labelMap);
  LabelTable table;
  if (!in.labelTable.empty()) table = readLabelTable(in.labelTable);
  const auto specs =
      chooseStructures(labels, in.labelTable.empty() ? nullptr : &table, in.choices, in.boneLabels);
  std::vector<core::Structure> out;
  DistanceFieldParams params;
  params.paddingMm = std::max(params.paddingMm, 4.0 * in.marginMm);
  for (const auto& s : specs) {
    if (s.bone) continue;
    core::Structure st;
    st.name = s.segment.name;
    st.label = s.segment.label;
    st.rgb = s.segment.rgb;
    st.marginMm = in.marginMm;
    st.field = structureDistanceField(labels, s.segment, params);
    out.push_back(std::move(st));
  }
  if (out.empty()) {
    throw InputError(in.labelMap.string() +
                     ": every chosen label is a bone label; no structure "
                     "at risk left");
  }
  if (notes != nullptr) notes->insert(notes->end(), labels.notes.begin(), labels.notes.end());
  return out;
}

}  // namespace tetdrill::io
