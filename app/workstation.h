// Workstation: builds the main window and its views and wires them to the device link, the
// virtual module and the PDR pipeline. The only place that knows every part of the program.
#pragma once

#include <QObject>
#include <QString>
#include <memory>

namespace beltnav::widgets {
class MainWindow;
}

namespace beltnav::app {

class Workstation : public QObject {
    Q_OBJECT
  public:
    struct Options {
        QString port;  ///< serial path to open at start; empty: auto
        bool force_virtual = false;
        QString replay;  ///< recording to replay at start
        QString page;    ///< "calibrate" or "walk"
    };

    explicit Workstation(const Options& options, QObject* parent = nullptr);
    ~Workstation() override;

    void show();
    widgets::MainWindow* window() const { return window_.get(); }
    /// Grabs the main window into a PNG; false when the file cannot be written.
    bool saveScreenshot(const QString& path) const;

  private:
    Options options_;
    std::unique_ptr<widgets::MainWindow> window_;
};

}  // namespace beltnav::app
