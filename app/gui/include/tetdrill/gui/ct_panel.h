// SPDX-License-Identifier: AGPL-3.0-or-later
// The CT workflow: metadata, three linked slice views with window presets, the bone threshold
// with live overlay and histogram, an ROI box in mm, clean-up options, and meshing on a worker
// thread with per-stage progress and Cancel.
#pragma once
#include <QFutureWatcher>
#include <QWidget>

#include <atomic>
#include <memory>

#include "tetdrill/core/tet_mesh.h"
#include "tetdrill/io/bone_mesher.h"
#include "tetdrill/io/ct_volume.h"
#include "tetdrill/io/segmentation.h"

class QCheckBox;
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineSeries;
class QProgressBar;
class QPushButton;
class QSpinBox;
class QValueAxis;
class QChart;

namespace tetdrill::gui {

class SliceView;
struct WindowOptions;

/// Outcome of a meshing job (worker thread -> GUI thread).
struct MeshJob {
  std::shared_ptr<core::TetMesh> mesh;
  QString error;
  QString summary;
};

/// CT tab.
class CtPanel : public QWidget {
  Q_OBJECT

 public:
  explicit CtPanel(const WindowOptions& options, QWidget* parent = nullptr);
  ~CtPanel() override;

  /// Loads a CT (io::loadCt with the HU offset of the options) and shows it. Throws InputError.
  void openVolume(const QString& path);
  [[nodiscard]] bool hasVolume() const { return volume_ != nullptr; }
  /// Segmentation parameters from the controls (threshold, ROI, clean-up).
  [[nodiscard]] io::SegmentationParams segmentationParams() const;
  /// Segments and meshes on the calling thread (automation). Throws tetdrill::Error.
  core::TetMesh meshNow();

 signals:
  /// A mesh was built by the worker.
  void meshReady(const QString& source, std::shared_ptr<core::TetMesh> mesh);
  /// Loading, segmentation or meshing failed (message is one line).
  void failed(const QString& what, const QString& message);
  /// Per-stage progress, for the GUI thread only.
  void progressed(const QString& stage, double fraction);

 private:
  void startMeshing();
  void cancelMeshing();
  void onMeshFinished();
  void updateOverlay();
  void updateHistogram();
  void applyWindowPreset(int index);
  void setCrosshair(const core::Vec3& ijk);
  /// A box drawn on a slice view: its extent on index axes u and v replaces the ROI's there.
  void applyDrawnRoi(const core::Vec3& a, const core::Vec3& b, int u, int v);
  /// The ROI spin boxes (mm) as a box of continuous voxel indices (through its 8 corners).
  void roiIndexBox(core::Vec3& lo, core::Vec3& hi) const;
  void updateRoiViews();

  double huOffset_ = 0.0;
  QString path_;
  std::shared_ptr<const io::CtVolume> volume_;
  SliceView* views_[3] = {nullptr, nullptr, nullptr};
  QLabel* info_ = nullptr;
  QComboBox* windowPreset_ = nullptr;
  QDoubleSpinBox* lower_ = nullptr;
  QDoubleSpinBox* upper_ = nullptr;
  QCheckBox* overlay_ = nullptr;
  QCheckBox* roiOn_ = nullptr;
  QDoubleSpinBox* roi_[6] = {};
  QDoubleSpinBox* minComponent_ = nullptr;
  QDoubleSpinBox* closing_ = nullptr;
  QSpinBox* targetTriangles_ = nullptr;
  QPushButton* meshButton_ = nullptr;
  QPushButton* cancelButton_ = nullptr;
  QProgressBar* progress_ = nullptr;
  QLabel* stage_ = nullptr;
  QLineSeries* histogram_ = nullptr;
  QLineSeries* lowerLine_ = nullptr;
  QLineSeries* upperLine_ = nullptr;
  QValueAxis* histX_ = nullptr;
  QValueAxis* histY_ = nullptr;
  std::shared_ptr<std::atomic<bool>> cancel_;
  QFutureWatcher<MeshJob>* watcher_ = nullptr;
};

}  // namespace tetdrill::gui
