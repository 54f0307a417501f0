// The serial ports a user can pick: what QSerialPortInfo lists plus the Bluetooth rfcomm
// nodes it does not. Ptys and symlinks are never listed, so the GUI also takes a typed path.
#pragma once

#include <QString>
#include <optional>
#include <vector>

namespace beltnav::device {

struct SerialPortEntry {
    QString path;         ///< full device path, e.g. /dev/ttyUSB0
    QString description;  ///< for people: "CP2102 USB to UART (Silicon Labs)", "Bluetooth rfcomm"
    bool listed_by_qt = false;
};

/// Ports sorted by path, without duplicates. `dev_dir` is for tests (default /dev).
std::vector<SerialPortEntry> availableSerialPorts(const QString& dev_dir = QStringLiteral("/dev"));

/// True when `wanted` (a port as the operator typed it: a listed path, a symlink to one such
/// as /dev/serial/by-id/..., or a bare name such as ttyUSB0, meaning /dev/ttyUSB0) is one of
/// `ports`. What the workstation asks of a remembered port before it reconnects to it at
/// start: a pty or a plain file that happens to exist is never one.
bool isListedPort(const QString& wanted, const std::vector<SerialPortEntry>& ports);

/// True when two ports as typed name one device: the same path, a bare name and its /dev path,
/// or two names that resolve to one file (/dev/serial/by-id/... and the /dev/ttyUSB0 it links
/// to, a symlink beltnav-sim made and its pty). Names of nothing are compared as written.
bool samePort(const QString& a, const QString& b);

/// A process whose controlling terminal a port is.
struct TerminalUser {
    qint64 pid = 0;
    QString command;  ///< its name as /proc gives it, e.g. "bash"
};

/// The first process (lowest pid) whose controlling terminal `path` is, if any: a shell's pty,
/// a console's getty. Such a terminal is never a module, and opening it would read another
/// program's keystrokes: a dead simulator's /dev/pts/N is soon a new terminal's. Linux: read
/// from `proc_dir`/PID/stat (the tty_nr field); nullopt when `path` is no character device.
/// A bare name is one in /dev, as for QSerialPort ("tty1" is /dev/tty1).
std::optional<TerminalUser> terminalUser(const QString& path,
                                         const QString& proc_dir = QStringLiteral("/proc"));

}  // namespace beltnav::device
