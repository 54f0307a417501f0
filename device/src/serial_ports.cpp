// Port listing: QSerialPortInfo, plus /dev/rfcomm* (bound Bluetooth serial ports) which Qt's
// udev enumeration skips.
#include "beltnav/device/serial_ports.h"

#include <sys/stat.h>
#include <sys/sysmacros.h>

#include <QDir>
#include <QFile>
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

std::optional<TerminalUser> terminalUser(const QString& path, const QString& proc_dir) {
    struct stat st {};
    if (::stat(QFile::encodeName(portPath(path)).constData(), &st) != 0 || !S_ISCHR(st.st_mode))
        return std::nullopt;
    // /proc/PID/stat's tty_nr is the kernel's own device encoding: minor bits 0-7 and 12-19,
    // major bits 8-19 of the low word.
    const unsigned maj = major(st.st_rdev);
    const unsigned min = minor(st.st_rdev);
    const qint64 tty_nr = (min & 0xffu) | (maj << 8) | (static_cast<qint64>(min & ~0xffu) << 12);
    if (tty_nr == 0)
        return std::nullopt;  // what a process without a terminal has
    std::optional<TerminalUser> first;
    const QDir proc(proc_dir);
    for (const QString& name : proc.entryList(QDir::Dirs | QDir::NoDotAndDotDot)) {
        bool numeric = false;
        const qint64 pid = name.toLongLong(&numeric);
        if (!numeric || (first && pid >= first->pid))
            continue;
        QFile f(proc.filePath(name + QStringLiteral("/stat")));
        if (!f.open(QIODevice::ReadOnly))
            continue;  // the process ended meanwhile
        // "PID (COMM) STATE PPID PGRP SESSION TTY_NR ...": COMM may hold spaces and ')'.
        const QByteArray line = f.readLine(4096);
        const qsizetype open = line.indexOf('(');
        const qsizetype close = line.lastIndexOf(')');
        if (open < 0 || close < open)
            continue;
        const QList<QByteArray> fields = line.mid(close + 2).split(' ');
        if (fields.size() < 5 || fields[4].toLongLong() != tty_nr)
            continue;
        first = TerminalUser{pid, QString::fromLocal8Bit(line.mid(open + 1, close - open - 1))};
    }
    return first;
}

}  // namespace beltnav::device
