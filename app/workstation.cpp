// Workstation wiring.
#include "workstation.h"

#include <QDir>
#include <QFileInfo>
#include <QPixmap>

#include "beltnav/widgets/main_window.h"

namespace beltnav::app {

Workstation::Workstation(const Options& options, QObject* parent)
    : QObject(parent), options_(options), window_(std::make_unique<widgets::MainWindow>()) {
    window_->restoreWindowState();
}

Workstation::~Workstation() = default;

void Workstation::show() {
    window_->show();
}

bool Workstation::saveScreenshot(const QString& path) const {
    const QFileInfo info(path);
    QDir().mkpath(info.absolutePath());
    return window_->grab().save(path, "PNG");
}

}  // namespace beltnav::app
