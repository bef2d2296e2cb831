// SPDX-License-Identifier: AGPL-3.0-or-later
// Multi-label maps of structures (from 3D Slicer, ITK-SNAP, TotalSegmentator...) beside a CT:
// loading (NRRD incl. Slicer's .seg.nrrd, NIfTI, MetaImage), label tables (JSON, ITK-SNAP label
// descriptions, Slicer colour tables, TSV), choosing the structures and resampling into the CT
// frame (nearest label, LPS mm). Every problem is an InputError naming the file.
#pragma once
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "tetdrill/io/ct_volume.h"

namespace tetdrill::io {

/// A segment as a file or table describes it.
struct SegmentInfo {
  std::int32_t label = 0;  ///< value in its layer
  int layer = 0;           ///< layer (Slicer segmentations with overlapping segments have several)
  std::string name;
  std::array<std::uint8_t, 3> rgb{128, 128, 128};
  bool hasColour = false;
};

/// A label map on its own grid (LPS mm). Most files have one layer; Slicer segmentations whose
/// segments overlap have one layer per group of non-overlapping segments.
struct LabelVolume : ImageGrid {
  std::vector<std::vector<std::int32_t>> layers;  ///< each numVoxels() labels, 0 = background
  std::vector<SegmentInfo> segments;  ///< described by the file (.seg.nrrd); may be empty
  std::string format;                 ///< "Slicer segmentation", "NRRD", "NIfTI" or "MetaImage"
  std::string file;                   ///< where it came from (for messages)
  std::vector<std::string> notes;     ///< what the loader or resampling did, one line each

  /// Voxels of `label` in `layer`.
  [[nodiscard]] std::size_t count(std::int32_t label, int layer = 0) const;
  /// Non-zero labels present in `layer`, sorted.
  [[nodiscard]] std::vector<std::int32_t> labelsPresent(int layer = 0) const;
  /// Voxel index box (inclusive, per axis lo/hi) of the segment's voxels. Throws InputError
  /// naming the file when the segment's layer does not exist or the segment has no voxel.
  [[nodiscard]] std::array<std::array<long long, 3>, 2> voxelBox(const SegmentInfo& segment) const;
};

/// Loads a label map: .nrrd/.nhdr (a 3D Slicer .seg.nrrd gives segment names, colours, label
/// values and layers from its Segment<N>_Name/_Color/_LabelValue/_Layer header keys), .nii/
/// .nii.gz, .mha/.mhd. Integer or integral-valued voxels only. Throws InputError (one line,
/// naming the file) on unreadable files, non-integer labels and corrupt segment headers.
LabelVolume loadLabelVolume(const std::filesystem::path& file);

/// Names and colours by label value.
struct LabelTable {
  std::map<std::int32_t, SegmentInfo> entries;
  std::string file;
};

/// Reads a label table, format chosen by content: JSON (`{"79": "spinal_cord"}`,
/// `{"79": {"name": ..., "color": [r,g,b]}}` or `[{"label": 79, "name": ..., "color": ...}]`,
/// colours 0..255), an ITK-SNAP label description (`IDX R G B A VIS MSH "LABEL"`), a 3D Slicer
/// colour table (`label name R G B A`) or a TSV/whitespace `label name` list with an optional
/// header line (TotalSegmentator's class map). Throws InputError "FILE:LINE: problem".
LabelTable readLabelTable(const std::filesystem::path& file);

/// One `--structure` option: "79=spinal_cord" or "79" (name from the file or table).
struct StructureChoice {
  std::int32_t label = 0;
  std::string name;  ///< empty: take it from the file or table
};
/// Parses "LABEL[=NAME]". Throws InputError naming the option text.
StructureChoice parseStructureChoice(const std::string& text);

/// A structure chosen from a label map: which label of which layer, its name and colour.
struct StructureSpec {
  SegmentInfo segment;
  bool bone = false;  ///< a bone label (joins the drillable bone instead of being protected)
};

/// Chooses the structures of `labels`: the `choices` when given, else every label present (and
/// every segment the file describes). Names come from the choice, then the file, then `table`.
/// Labels listed in `boneLabels` are marked bone. Throws InputError (naming the file) when a
/// chosen label has no name ("label values not in the table: ..."), or a chosen structure has no
/// voxel ("empty structure").
std::vector<StructureSpec> chooseStructures(const LabelVolume& labels, const LabelTable* table,
                                            const std::vector<StructureChoice>& choices,
                                            const std::vector<std::int32_t>& boneLabels);

/// The label map on `target`'s grid (nearest label, physical LPS positions). Same geometry: a
/// copy. Same lattice (e.g. a flipped axis): exact re-indexing. Same size and spacing but shifted
/// or rotated by at most a voxel: resampled with a note; by more: InputError "frames disagree".
/// Otherwise resampled where the two overlap; no overlap: InputError.
LabelVolume resampleLabels(const LabelVolume& labels, const ImageGrid& target);

/// Distinct display colour for label values without one (stable per value).
std::array<std::uint8_t, 3> defaultColour(std::int32_t label);

}  // namespace tetdrill::io
