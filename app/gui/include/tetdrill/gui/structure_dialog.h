// SPDX-License-Identifier: AGPL-3.0-or-later
// File > Load structures…: the label map beside the CT, an optional label table, which labels
// (LABEL[=NAME], comma separated; empty: every label present), bone labels and the margin, as
// the command line's --structures, --label-table, --structure, --bone-labels and --margin.
#pragma once
#include <QDialog>

#include "tetdrill/gui/structure_watch.h"

class QDoubleSpinBox;
class QLineEdit;

namespace tetdrill::gui {

class StructureDialog : public QDialog {
  Q_OBJECT

 public:
  explicit StructureDialog(QWidget* parent = nullptr);
  /// What was entered (not yet checked: parseStructureOptions does that).
  [[nodiscard]] StructureOptions options() const;

 private:
  QLineEdit* labelMap_ = nullptr;
  QLineEdit* table_ = nullptr;
  QLineEdit* choices_ = nullptr;
  QLineEdit* bone_ = nullptr;
  QDoubleSpinBox* margin_ = nullptr;
};

}  // namespace tetdrill::gui
