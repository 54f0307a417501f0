// A horizontal meter of how still the module is (0..1 from core::StillnessDetector), green
// once still, amber while settling, red with motion, with the levels in words beside it.
#pragma once

#include <QWidget>

namespace beltnav::widgets {

class StillnessMeter : public QWidget {
    Q_OBJECT
  public:
    explicit StillnessMeter(QWidget* parent = nullptr);

    /// `stillness` and `hold` in 0..1; `still` once the detector says so.
    void setLevels(double stillness, double hold, bool still, const QString& detail);
    double stillness() const { return stillness_; }
    bool still() const { return still_; }
    /// The meter's state in a word, written before the detail: "still", "steadying" while
    /// the module calms (the bar partly filled), "moving".
    QString stateText() const;
    QSize sizeHint() const override { return {260, 34}; }
    QSize minimumSizeHint() const override { return {140, 34}; }

  protected:
    void paintEvent(QPaintEvent* event) override;

  private:
    double stillness_ = 0.0;
    double hold_ = 0.0;
    bool still_ = false;
    QString detail_;
};

}  // namespace beltnav::widgets
