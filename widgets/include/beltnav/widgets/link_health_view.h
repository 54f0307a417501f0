// Live link health and device information as a compact form of tabular numbers: what the
// connection panel shows under the port chooser. A view only: it draws what DeviceLink reports.
#pragma once

#include <QHash>
#include <QWidget>
#include <optional>

#include "beltnav/device/device_link.h"

class QFormLayout;
class QLabel;

namespace beltnav::widgets {

class LinkHealthView : public QWidget {
    Q_OBJECT
  public:
    explicit LinkHealthView(QWidget* parent = nullptr);

    void setHealth(const device::LinkHealth& health);
    void setDeviceInfo(const std::optional<device::DeviceInfo>& info);
    /// Whom the calibration in effect belongs to ("this module", "datasheet", another
    /// module's serial), the full sentence as tooltip; `warn` shows it in red.
    void setCalibrationMatch(const QString& text, const QString& tooltip, bool warn);
    /// The text shown for a field ("rate", "frames", "crc", "lost", "gaps", "reconnects",
    /// "age", "state", "serial", "firmware", "stored", "calibration"), for tests.
    QString fieldText(const QString& key) const;

  private:
    QLabel* addField(QFormLayout* form, const QString& key, const QString& label);

    QHash<QString, QLabel*> fields_;
};

/// "Open", "Reconnecting", ... for people.
QString transportStateName(device::Transport::State state);

}  // namespace beltnav::widgets
