// The first-run welcome: a calm panel above the pages saying where the operator is (the
// virtual module or a real one) and what to do next, with a button for each. Dismissible,
// with "Don't show again" kept in QSettings; Help > Welcome brings it back.
#pragma once

#include <QFrame>

class QCheckBox;
class QLabel;
class QPushButton;

namespace beltnav::widgets {

class WelcomePanel : public QFrame {
    Q_OBJECT
  public:
    explicit WelcomePanel(QWidget* parent = nullptr);

    /// True once the operator closed the panel with "Don't show again" ticked.
    static bool dontShowAgain();
    static void setDontShowAgain(bool on);

    /// The first line follows the link: the virtual module, or a real one by name.
    void setConnection(bool is_virtual, const QString& description);

    QCheckBox* dontShowAgainCheck() const { return dont_show_; }
    QPushButton* closeButton() const { return close_; }

  signals:
    void startCalibrationRequested();
    void showWalkRequested();
    void openExampleWalkRequested();
    void connectModuleRequested();
    void userGuideRequested();
    /// The panel was closed (the "Don't show again" choice is already stored).
    void dismissed();

  private:
    QLabel* where_ = nullptr;
    QCheckBox* dont_show_ = nullptr;
    QPushButton* close_ = nullptr;
};

}  // namespace beltnav::widgets
