// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/structures_panel.h"

#include <QHeaderView>
#include <QLabel>
#include <QPainter>
#include <QPixmap>
#include <QTableWidget>
#include <QVBoxLayout>

#include <algorithm>
#include <cmath>

#include "tetdrill/gui/structure_watch.h"
#include "tetdrill/render/structure_actors.h"

namespace tetdrill::gui {

namespace {

QIcon swatch(const std::array<std::uint8_t, 3>& rgb) {
  QPixmap p(14, 14);
  p.fill(Qt::transparent);
  QPainter painter(&p);
  painter.setPen(QColor(200, 200, 200));
  painter.setBrush(QColor(rgb[0], rgb[1], rgb[2]));
  painter.drawRect(0, 0, 13, 13);
  return QIcon(p);
}

/// A zero-width space after each '_': long names ("inferior_vena_cava") wrap there instead of
/// being cut off in the narrow dock.
constexpr QChar kBreak(0x200B);
QString wrappable(QString name) { return name.replace('_', QString('_') + kBreak); }

/// The level in the narrow dock (the status bar says it in full).
QString shortLevel(core::WarningLevel level) {
  return level == core::WarningLevel::InsideMargin ? QObject::tr("In margin") : levelLabel(level);
}

QColor levelColour(core::WarningLevel level) {
  if (level == core::WarningLevel::Clear) return QColor(150, 200, 150);
  const auto h = render::structureHighlight(level, {255, 255, 255});
  return QColor::fromRgbF(static_cast<float>(h.rgb[0]), static_cast<float>(h.rgb[1]),
                          static_cast<float>(h.rgb[2]));
}

}  // namespace

StructuresPanel::StructuresPanel(QWidget* parent) : QWidget(parent) {
  setObjectName("structuresPanel");
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(4, 4, 4, 4);
  hint_ =
      new QLabel(tr("No structures at risk. File > Load structures… reads a label map "
                    "(3D Slicer .seg.nrrd, NIfTI, NRRD, MetaImage) beside the mesh."));
  hint_->setWordWrap(true);
  layout->addWidget(hint_);
  table_ = new QTableWidget(0, kColumns);
  table_->setObjectName("structuresTable");
  // Units in the headers, so that the columns stay narrow and long names fit.
  table_->setHorizontalHeaderLabels(
      {tr("Structure"), tr("Margin\nmm"), tr("Dist.\nmm"), tr("Level")});
  table_->setWordWrap(true);
  table_->verticalHeader()->hide();
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->horizontalHeader()->setSectionResizeMode(kName, QHeaderView::Stretch);
  for (int c = kMargin; c < kLevel; ++c)
    table_->horizontalHeader()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
  // The level column fits its widest text from the start, so the name column does not change
  // width (and rewrap) as levels change.
  int levelWidth = 0;
  for (auto l : {core::WarningLevel::Clear, core::WarningLevel::Approaching,
                 core::WarningLevel::InsideMargin, core::WarningLevel::Touching})
    levelWidth = std::max(levelWidth, table_->fontMetrics().horizontalAdvance(shortLevel(l)));
  table_->horizontalHeader()->setSectionResizeMode(kLevel, QHeaderView::Fixed);
  table_->setColumnWidth(kLevel, levelWidth + 16);
  table_->verticalHeader()->setMinimumSectionSize(26);
  // Long names wrap at their underscores: rows follow the name column's width.
  connect(table_->horizontalHeader(), &QHeaderView::sectionResized, table_,
          &QTableWidget::resizeRowsToContents);
  table_->setToolTip(
      tr("Distance: from the burr's surface to the structure (mm). Margins: "
         "approaching below 2 × margin, inside the margin, touching at 0."));
  table_->hide();
  layout->addWidget(table_);
  connect(table_, &QTableWidget::itemChanged, this, [this](QTableWidgetItem* item) {
    if (item->column() == kName)
      emit visibilityToggled(item->row(), item->checkState() == Qt::Checked);
  });
}

void StructuresPanel::setStructures(const std::vector<core::Structure>& structures,
                                    const QString& source) {
  const QSignalBlocker block(table_);
  table_->setRowCount(static_cast<int>(structures.size()));
  for (int r = 0; r < static_cast<int>(structures.size()); ++r) {
    const core::Structure& s = structures[static_cast<std::size_t>(r)];
    auto* name = new QTableWidgetItem(swatch(s.rgb), wrappable(QString::fromStdString(s.name)));
    name->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
    name->setCheckState(Qt::Checked);
    name->setToolTip(tr("%1: label %2 of %3; uncheck to hide it")
                         .arg(QString::fromStdString(s.name))
                         .arg(s.label)
                         .arg(source));
    table_->setItem(r, kName, name);
    auto* margin = new QTableWidgetItem(QString::number(s.marginMm, 'f', 2));
    margin->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table_->setItem(r, kMargin, margin);
    auto* distance = new QTableWidgetItem(QString::fromUtf8("–"));
    distance->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table_->setItem(r, kDistance, distance);
    table_->setItem(r, kLevel, new QTableWidgetItem(shortLevel(core::WarningLevel::Clear)));
  }
  table_->resizeRowsToContents();
  hint_->setVisible(structures.empty());
  table_->setVisible(!structures.empty());
}

void StructuresPanel::setReadings(const std::vector<core::BurrDistance>& distances,
                                  const std::vector<core::Structure>& structures) {
  const QSignalBlocker block(table_);
  const int n = std::min({table_->rowCount(), static_cast<int>(distances.size()),
                          static_cast<int>(structures.size())});
  for (int r = 0; r < n; ++r) {
    const double d = distances[static_cast<std::size_t>(r)].distanceMm;
    const core::WarningLevel level =
        core::classifyDistance(d, structures[static_cast<std::size_t>(r)].marginMm);
    table_->item(r, kDistance)
        ->setText(std::isfinite(d) ? QString::number(d, 'f', 2) : QString::fromUtf8("–"));
    QTableWidgetItem* l = table_->item(r, kLevel);
    l->setText(shortLevel(level));
    l->setForeground(levelColour(level));
  }
}

int StructuresPanel::rowCount() const { return table_->rowCount(); }

QString StructuresPanel::name(int row) const {
  return table_->item(row, kName)->text().remove(kBreak);
}

bool StructuresPanel::checked(int row) const {
  return table_->item(row, kName)->checkState() == Qt::Checked;
}

void StructuresPanel::setChecked(int row, bool on) {
  table_->item(row, kName)->setCheckState(on ? Qt::Checked : Qt::Unchecked);
}

}  // namespace tetdrill::gui
