// SPDX-License-Identifier: AGPL-3.0-or-later
#include "tetdrill/gui/stats_panel.h"

#include <QChart>
#include <QChartView>
#include <QFontMetrics>
#include <QFormLayout>
#include <QLabel>
#include <QLineSeries>
#include <QMap>
#include <QVBoxLayout>
#include <QValueAxis>

#include <algorithm>

#include "chart_axes.h"

namespace tetdrill::gui {

namespace {

constexpr double kWindowS = 120.0;
constexpr int kMaxPoints = 600;

QChart* makeChart(const QString& title, QLineSeries* a, QLineSeries* b, QLineSeries* c,
                  QValueAxis*& x, QValueAxis*& y, const QString& yTitle) {
  auto* chart = new QChart();
  chart->setTitle(title);
  chart->setTheme(QChart::ChartThemeDark);
  chart->setBackgroundRoundness(0);
  chart->setMargins(QMargins(2, 2, 2, 2));
  QFont f = chart->titleFont();
  f.setPointSizeF(f.pointSizeF() * 0.9);
  chart->setTitleFont(f);
  x = new QValueAxis();
  y = new QValueAxis();
  x->setTitleText("time (s)");
  y->setTitleText(yTitle);
  chart->addAxis(x, Qt::AlignBottom);
  chart->addAxis(y, Qt::AlignLeft);
  for (QLineSeries* s : {a, b, c}) {
    if (s == nullptr) continue;
    chart->addSeries(s);
    s->attachAxis(x);
    s->attachAxis(y);
  }
  detail::setRoundTicks(x, 0, 10);
  detail::setRoundTicks(y, 0, 1);
  return chart;
}

void trim(QLineSeries* s) {
  if (s->count() > kMaxPoints) s->removePoints(0, s->count() - kMaxPoints);
}

}  // namespace

StatsPanel::StatsPanel(QWidget* parent) : QWidget(parent) {
  auto* layout = new QVBoxLayout(this);
  auto* form = new QFormLayout();
  form_ = form;
  const std::pair<const char*, const char*> rows[] = {
      {"roots", "Root tets"},        {"nodes", "Nodes"},
      {"faces", "Visible faces"},    {"triangles", "Rendered triangles"},
      {"removed", "Removed volume"}, {"burr", "Burr"},
      {"frame", "Frame time"},       {"erode", "Erosion step"},
      {"update", "Surface update"},  {"device", "Device"},
      {"haptic", "Haptic loop"},     {"collision", "Collision loop"},
      {"drops", "Dropped surfaces"}, {"force", "Force"},
  };
  for (const auto& [key, text] : rows) {
    auto* l = new QLabel("–");
    l->setObjectName(QString("stat_") + key);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
    // Long values (a device's script path) are clipped, never widening the dock and with it the
    // window; the whole text is in the tooltip.
    l->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Preferred);
    labels_.insert(key, l);
    form->addRow(QString(text) + ":", l);
  }
  layout->addLayout(form);

  nodes_ = new QLineSeries();
  nodes_->setName("nodes");
  faces_ = new QLineSeries();
  faces_->setName("faces");
  frame_ = new QLineSeries();
  frame_->setName("frame");
  erode_ = new QLineSeries();
  erode_->setName("erosion");
  update_ = new QLineSeries();
  update_->setName("surface");
  auto* counts = new QChartView(
      makeChart("Hierarchy (Fig. 4a)", nodes_, faces_, nullptr, countX_, countY_, "×1000"));
  auto* times = new QChartView(
      makeChart("Update times (Fig. 4b)", frame_, erode_, update_, timeX_, timeY_, "ms"));
  renderHz_ = new QLineSeries();
  renderHz_->setName("render");
  collisionHz_ = new QLineSeries();
  collisionHz_->setName("collision");
  hapticHz_ = new QLineSeries();
  hapticHz_->setName("haptic");
  force_ = new QLineSeries();
  force_->setName("force");
  auto* rates = new QChartView(makeChart("Loop rates, device (Fig. 4)", renderHz_, collisionHz_,
                                         hapticHz_, rateX_, rateY_, "Hz"));
  rates->setObjectName("loopRatesChart");
  auto* force = new QChartView(makeChart("Force", force_, nullptr, nullptr, forceX_, forceY_, "N"));
  force->setObjectName("forceChart");
  for (QChartView* v : {counts, times, rates, force}) {
    v->setRenderHint(QPainter::Antialiasing);
    v->setMinimumHeight(190);
    layout->addWidget(v, 1);
  }
  countsView_ = counts;
  timesView_ = times;
  ratesView_ = rates;
  forceView_ = force;
  setDeviceMode(false);
}

QLabel* StatsPanel::label(const QString& key) { return labels_.value(key, nullptr); }

void StatsPanel::setValue(const QString& key, const QString& text) {
  if (QLabel* l = label(key)) {
    // Too long for the dock (a script's path): elided in the middle, whole in the tooltip.
    const int room = l->isVisible() ? l->contentsRect().width() : 0;
    l->setText(room > 40 ? QFontMetrics(l->font()).elidedText(text, Qt::ElideMiddle, room) : text);
    l->setToolTip(text);
  }
}

void StatsPanel::addSample(const StatsSample& s) {
  // Counts are plotted in thousands: short axis labels up to tens of millions of nodes.
  nodes_->append(s.timeS, s.nodes / 1000.0);
  faces_->append(s.timeS, s.visibleFaces / 1000.0);
  frame_->append(s.timeS, s.frameMs);
  erode_->append(s.timeS, s.erodeMs);
  update_->append(s.timeS, s.updateMs);
  for (QLineSeries* l : {nodes_, faces_, frame_, erode_, update_}) trim(l);
  maxCount_ = std::max({maxCount_, s.nodes, s.visibleFaces});
  maxMs_ = std::max({maxMs_, s.frameMs, s.erodeMs, s.updateMs});
  const double x0 = std::max(0.0, s.timeS - kWindowS);
  const double x1 = std::max(10.0, s.timeS);
  detail::setRoundTicks(countX_, x0, x1);
  detail::setRoundTicks(timeX_, x0, x1);
  detail::setRoundTicks(countY_, 0, maxCount_ / 1000.0 * 1.1);
  detail::setRoundTicks(timeY_, 0, maxMs_ * 1.1);
}

void StatsPanel::addLoopSample(const LoopSample& s) {
  renderHz_->append(s.timeS, s.renderHz);
  collisionHz_->append(s.timeS, s.collisionHz);
  hapticHz_->append(s.timeS, s.hapticHz);
  force_->append(s.timeS, s.forceN);
  for (QLineSeries* l : {renderHz_, collisionHz_, hapticHz_, force_}) trim(l);
  maxHz_ = std::max({maxHz_, s.renderHz, s.collisionHz, s.hapticHz});
  maxForce_ = std::max(maxForce_, s.forceN);
  const double x0 = std::max(0.0, s.timeS - kWindowS);
  const double x1 = std::max(10.0, s.timeS);
  detail::setRoundTicks(rateX_, x0, x1);
  detail::setRoundTicks(forceX_, x0, x1);
  detail::setRoundTicks(rateY_, 0, maxHz_ * 1.1);
  detail::setRoundTicks(forceY_, 0, maxForce_ * 1.1);
}

void StatsPanel::setDeviceMode(bool on) {
  if (on == deviceMode_) return;
  deviceMode_ = on;
  // The surface update stays: a device session's render-cell update is timed too.
  for (const char* key : {"nodes", "faces", "erode"}) form_->setRowVisible(label(key), !on);
  for (const char* key : {"device", "haptic", "collision", "drops", "force"})
    form_->setRowVisible(label(key), on);
  countsView_->setVisible(!on);
  timesView_->setVisible(!on);
  ratesView_->setVisible(on);
  forceView_->setVisible(on);
}

void StatsPanel::clearPlots() {
  setDeviceMode(false);
  for (QLineSeries* l : {nodes_, faces_, frame_, erode_, update_}) l->clear();
  for (QLineSeries* l : {renderHz_, collisionHz_, hapticHz_, force_}) l->clear();
  maxHz_ = 10.0;
  maxForce_ = 0.5;
  maxCount_ = 1.0;
  maxMs_ = 1.0;
}

}  // namespace tetdrill::gui
