// One JSON object per file.
#include "beltnav/device/json_file.h"

#include <QFile>
#include <QJsonDocument>
#include <QJsonParseError>

#include "beltnav/device/save_file.h"

namespace beltnav::device {

bool readJsonObjectFile(const QString& path, QJsonObject& object, QString* error) {
    QFile file(path);
    if (!file.open(QIODevice::ReadOnly)) {
        if (error)
            *error = file.errorString();
        return false;
    }
    QJsonParseError parse_error;
    const QJsonDocument doc = QJsonDocument::fromJson(file.readAll(), &parse_error);
    if (!doc.isObject()) {
        if (error)
            *error = parse_error.error != QJsonParseError::NoError
                         ? QStringLiteral("invalid JSON at byte %1: %2")
                               .arg(parse_error.offset)
                               .arg(parse_error.errorString())
                         : QStringLiteral("not a JSON object");
        return false;
    }
    object = doc.object();
    return true;
}

bool writeJsonObjectFile(const QString& path, const QJsonObject& object, QString* error) {
    return saveFile(path, QJsonDocument(object).toJson(QJsonDocument::Indented), error);
}

}  // namespace beltnav::device
