// Replay controls: open a recording, speed (1×, 4×, as fast as possible), a progress bar.
#pragma once

#include <QWidget>

class QComboBox;
class QProgressBar;
class QPushButton;

namespace beltnav::widgets {

class ReplayBar : public QWidget {
    Q_OBJECT
  public:
    explicit ReplayBar(QWidget* parent = nullptr);

    /// 1, 4 or 0 (as fast as possible).
    double speed() const;
    void setSpeed(double speed);
    void setProgress(double position_s, double duration_s);
    void setReplaying(bool replaying, const QString& name = {});
    QProgressBar* progressBar() const { return progress_; }

  signals:
    void openRequested();
    void stopRequested();
    void speedChanged(double speed);

  private:
    QPushButton* open_ = nullptr;
    QPushButton* stop_ = nullptr;
    QComboBox* speed_ = nullptr;
    QProgressBar* progress_ = nullptr;
};

}  // namespace beltnav::widgets
