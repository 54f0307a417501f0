// The beltnav main window: a page per task (calibrate, walk) in the centre, the connection and
// link health in a dock, menus with shortcuts, a status bar, and window state kept in QSettings.
// The window only arranges views; app/ wires them to the device link and the pipeline.
#pragma once

#include <QMainWindow>
#include <QString>
#include <functional>

#include "beltnav/device/device_link.h"

class QAction;
class QLabel;
class QTabWidget;

namespace beltnav::widgets {

/// The status colour of a link of that quality (a style sheet for a QLabel).
QString linkQualityStyle(device::LinkQuality quality);

class MainWindow : public QMainWindow {
    Q_OBJECT
  public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    /// Adds a central page; returns its index.
    int addPage(QWidget* page, const QString& title, const QIcon& icon = {});
    /// Shows the page at `index`.
    void showPage(int index);
    QTabWidget* pages() const { return pages_; }
    /// Puts `banner` (e.g. the welcome panel) above the pages; the window owns it.
    void setBanner(QWidget* banner);
    /// Puts `widget` in a dock on the given side; the dock's toggle goes into the View menu.
    QDockWidget* addDock(QWidget* widget, const QString& title, const QString& object_name,
                         Qt::DockWidgetArea area);

    /// Permanent status-bar texts: the link state and the current activity.
    void setLinkStatus(const QString& text, device::LinkQuality quality);
    void setActivity(const QString& text);

    /// Menu actions app/ connects to. Owned by the window.
    struct Actions {
        QAction* open_recording = nullptr;
        QAction* import_calibration = nullptr;
        QAction* export_calibration = nullptr;
        QAction* export_path = nullptr;
        QAction* quit = nullptr;
        QAction* connect = nullptr;
        QAction* disconnect = nullptr;
        QAction* use_virtual = nullptr;
        QAction* start_walk = nullptr;
        QAction* stop_walk = nullptr;
        QAction* record = nullptr;
        QAction* user_guide = nullptr;
        QAction* welcome = nullptr;
        QAction* about = nullptr;
    };
    const Actions& actions() const { return actions_; }
    /// File > Open Example: app/ fills it with the bundled examples.
    QMenu* exampleMenu() const { return example_menu_; }

    /// Restores geometry and dock layout saved by a previous run (call after adding docks).
    void restoreWindowState();

    /// Asked when the window is about to close: what closing would end (e.g. "A walk is
    /// being recorded"), or empty when nothing. With a text, the operator confirms first.
    void setCloseGuard(std::function<QString()> guard) { close_guard_ = std::move(guard); }

  signals:
    void closing();

  protected:
    void closeEvent(QCloseEvent* event) override;
    bool eventFilter(QObject* watched, QEvent* event) override;

  private:
    std::function<QString()> close_guard_;
    void createActions();
    void createMenus();
    void showAbout();

    QTabWidget* pages_ = nullptr;
    QMenu* view_menu_ = nullptr;
    QMenu* example_menu_ = nullptr;
    QWidget* central_ = nullptr;
    QWidget* banner_holder_ = nullptr;
    QLabel* link_label_ = nullptr;
    QLabel* activity_label_ = nullptr;
    Actions actions_;
};

}  // namespace beltnav::widgets
