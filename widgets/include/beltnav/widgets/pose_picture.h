// One calibration pose as a picture (the box with the named axis up, from resources/poses),
// framed to show whether the module is in that pose now and whether it has been captured.
#pragma once

#include <QWidget>

class QSvgRenderer;

namespace beltnav::widgets {

class PosePicture : public QWidget {
    Q_OBJECT
  public:
    enum class Status { Empty, Capturing, Captured, Refused };

    /// `index`: 0..5 in core::AxisPose order (+X, −X, +Y, −Y, +Z, −Z).
    explicit PosePicture(int index, QWidget* parent = nullptr);

    void setDetected(bool detected);
    void setStatus(Status status);
    bool detected() const { return detected_; }
    Status status() const { return status_; }
    QSize sizeHint() const override { return {150, 120}; }  // grows with the page
    QSize minimumSizeHint() const override { return {104, 104}; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    QSvgRenderer* renderer_ = nullptr;
    bool detected_ = false;
    Status status_ = Status::Empty;
};

/// ":/beltnav/poses/x-up.svg" ... for pose index 0..5.
QString posePictureResource(int index);

}  // namespace beltnav::widgets
