// A module's serial number as people and files see it: eight upper-case hex digits.
#pragma once

#include <QString>
#include <cstdint>

namespace beltnav::device {

/// "5EB17000" for 0x5EB17000: what the Device box, the wizard, calibration files and reports
/// show, so the same module reads the same everywhere.
inline QString serialNumberText(std::uint32_t serial) {
    return QStringLiteral("%1").arg(serial, 8, 16, QLatin1Char('0')).toUpper();
}

}  // namespace beltnav::device
