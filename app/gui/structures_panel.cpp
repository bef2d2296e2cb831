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
  table_->setHorizontalHeaderLabels({tr("Structure"), tr("Margin"), tr("Distance"), tr("Level")});
  table_->verticalHeader()->hide();
  table_->setSelectionMode(QAbstractItemView::NoSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->horizontalHeader()->setSectionResizeMode(kName, QHeaderView::Stretch);
  for (int c = kMargin; c < kColumns; ++c)
    table_->horizontalHeader()->setSectionResizeMode(c, QHeaderView::ResizeToContents);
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
    auto* name = new QTableWidgetItem(swatch(s.rgb), QString::fromStdString(s.name));
    name->setFlags(Qt::ItemIsEnabled | Qt::ItemIsUserCheckable);
    name->setCheckState(Qt::Checked);
    name->setToolTip(tr("Label %1 of %2; uncheck to hide it").arg(s.label).arg(source));
    table_->setItem(r, kName, name);
    auto* margin = new QTableWidgetItem(QString("%1 mm").arg(s.marginMm, 0, 'f', 2));
    margin->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table_->setItem(r, kMargin, margin);
    auto* distance = new QTableWidgetItem(QString::fromUtf8("–"));
    distance->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
    table_->setItem(r, kDistance, distance);
    table_->setItem(r, kLevel, new QTableWidgetItem(levelLabel(core::WarningLevel::Clear)));
  }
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
        ->setText(std::isfinite(d) ? QString("%1 mm").arg(d, 0, 'f', 2) : QString::fromUtf8("–"));
    QTableWidgetItem* l = table_->item(r, kLevel);
    l->setText(levelLabel(level));
    l->setForeground(levelColour(level));
  }
}

int StructuresPanel::rowCount() const { return table_->rowCount(); }

QString StructuresPanel::name(int row) const { return table_->item(row, kName)->text(); }

bool StructuresPanel::checked(int row) const {
  return table_->item(row, kName)->checkState() == Qt::Checked;
}

void StructuresPanel::setChecked(int row, bool on) {
  table_->item(row, kName)->setCheckState(on ? Qt::Checked : Qt::Unchecked);
}

}  // namespace tetdrill::gui
