// SPDX-License-Identifier: AGPL-3.0-or-later
// The Structures dock: one row per structure at risk with its visibility checkbox, colour swatch,
// margin, the burr's current distance and the warning level (coloured as the view highlights it).
#pragma once
#include <QWidget>

#include <vector>

#include "tetdrill/core/structure_monitor.h"

class QLabel;
class QTableWidget;

namespace tetdrill::gui {

class StructuresPanel : public QWidget {
  Q_OBJECT

 public:
  /// Columns of the table.
  enum Column { kName = 0, kMargin, kDistance, kLevel, kColumns };

  explicit StructuresPanel(QWidget* parent = nullptr);

  /// One row per structure, all checked (visible); an empty list shows how to load some.
  void setStructures(const std::vector<core::Structure>& structures, const QString& source);
  /// The current distance (mm, burr surface to structure) and level of every row.
  void setReadings(const std::vector<core::BurrDistance>& distances,
                   const std::vector<core::Structure>& structures);
  /// Rows shown and their names (tests).
  [[nodiscard]] int rowCount() const;
  [[nodiscard]] QString name(int row) const;
  [[nodiscard]] bool checked(int row) const;
  /// Checks or unchecks a row as the user would (emits visibilityToggled).
  void setChecked(int row, bool on);

 signals:
  /// The user toggled a structure's checkbox.
  void visibilityToggled(int structure, bool visible);

 private:
  QTableWidget* table_ = nullptr;
  QLabel* hint_ = nullptr;
};

}  // namespace tetdrill::gui
