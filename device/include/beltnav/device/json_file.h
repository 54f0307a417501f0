// Reading and writing one JSON object per file, with a message for people on failure; shared
// by the scenario and truth files of the simulator.
#pragma once

#include <QJsonObject>
#include <QString>

namespace beltnav::device {

/// Reads `path` as one JSON object; false with `error` set (when given) if the file cannot be
/// opened or is not a JSON object.
bool readJsonObjectFile(const QString& path, QJsonObject& object, QString* error = nullptr);
/// Writes `object` to `path` (indented) through a temporary file renamed over it, so a failed
/// write leaves an existing file as it was; false with `error` set when the file cannot be
/// written.
bool writeJsonObjectFile(const QString& path, const QJsonObject& object, QString* error = nullptr);

}  // namespace beltnav::device
