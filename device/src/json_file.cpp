// One JSON object per file.
#include "beltnav/device/json_file.h"

#include <QFile>
#include <QJsonDocument>
#include <QJsonParseError>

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
            *error = parse_error.errorString();
        return false;
    }
    object = doc.object();
    return true;
}

bool writeJsonObjectFile(const QString& path, const QJsonObject& object, QString* error) {
    QFile file(path);
    if (!file.open(QIODevice::WriteOnly | QIODevice::Truncate)) {
        if (error)
            *error = file.errorString();
        return false;
    }
    file.write(QJsonDocument(object).toJson(QJsonDocument::Indented));
    return true;
}

}  // namespace beltnav::device
