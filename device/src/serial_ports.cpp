// Port listing: QSerialPortInfo, plus /dev/rfcomm* (bound Bluetooth serial ports) which Qt's
// udev enumeration skips.
#include "beltnav/device/serial_ports.h"

#include <QDir>
#include <QFileInfo>
#include <QSerialPortInfo>
#include <algorithm>

namespace beltnav::device {

std::vector<SerialPortEntry> availableSerialPorts(const QString& dev_dir) {
    std::vector<SerialPortEntry> out;
    for (const QSerialPortInfo& info : QSerialPortInfo::availablePorts()) {
        SerialPortEntry e;
        e.path = info.systemLocation();
        QStringList parts;
        if (!info.description().isEmpty())
            parts << info.description();
        if (!info.manufacturer().isEmpty())
            parts << QStringLiteral("(%1)").arg(info.manufacturer());
        e.description = parts.isEmpty() ? info.portName() : parts.join(u' ');
        e.listed_by_qt = true;
        out.push_back(e);
    }
    const QDir dir(dev_dir);
    for (const QString& name :
         dir.entryList({QStringLiteral("rfcomm*")}, QDir::System | QDir::Files, QDir::Name)) {
        const QString path = dir.absoluteFilePath(name);
        const bool known = std::any_of(out.begin(), out.end(),
                                       [&](const SerialPortEntry& e) { return e.path == path; });
        if (!known)
            out.push_back({path, QStringLiteral("Bluetooth serial (rfcomm)"), false});
    }
    std::sort(out.begin(), out.end(),
              [](const SerialPortEntry& a, const SerialPortEntry& b) { return a.path < b.path; });
    return out;
}

namespace {
// QSerialPort takes a name without a slash as one in /dev.
QString portPath(const QString& name) {
    return name.contains(u'/') ? name : QStringLiteral("/dev/") + name;
}
}  // namespace

bool isListedPort(const QString& wanted, const std::vector<SerialPortEntry>& ports) {
    if (wanted.isEmpty())
        return false;
    return std::any_of(ports.begin(), ports.end(),
                       [&](const SerialPortEntry& e) { return samePort(e.path, wanted); });
}

bool samePort(const QString& a, const QString& b) {
    if (a.isEmpty() || b.isEmpty())
        return a == b;  // "" is no port, and not /dev
    const QString pa = portPath(a);
    const QString pb = portPath(b);
    if (pa == pb)
        return true;
    const QString ta = QFileInfo(pa).canonicalFilePath();  // empty when it is not there
    return !ta.isEmpty() && ta == QFileInfo(pb).canonicalFilePath();
}

}  // namespace beltnav::device
