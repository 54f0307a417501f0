// Pictures and printed documents saved whole or not at all, as device::saveFile() saves text:
// encoded in memory first, then written beside the target and renamed over it.
#pragma once

#include <QByteArray>
#include <QString>

class QImage;
class QPixmap;
class QTextDocument;

namespace beltnav::widgets {

/// Saves `image` as PNG. Qt's own QImage::save() writes into the target as it encodes, so a
/// full disk left a truncated picture in place of the old one. False with `error` set to
/// "cannot write PATH: why" (nothing is written when the image cannot be encoded).
bool savePng(const QImage& image, const QString& path, QString* error = nullptr);
bool savePng(const QPixmap& pixmap, const QString& path, QString* error = nullptr);
/// The PNG bytes of `image`, for a file saved with others (device::saveFiles); empty, with
/// `error` naming `path`, when the image cannot be encoded.
QByteArray encodePng(const QImage& image, const QString& path, QString* error = nullptr);

/// Prints `document` to an A4 PDF (1200 dpi) and saves it as savePng() does.
bool savePdf(QTextDocument& document, const QString& path, QString* error = nullptr);

}  // namespace beltnav::widgets
