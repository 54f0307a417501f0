// Pictures and documents encoded in memory, then saved whole (device::saveFile).
#include "beltnav/widgets/image_file.h"

#include <QBuffer>
#include <QImage>
#include <QImageWriter>
#include <QPageSize>
#include <QPdfWriter>
#include <QPixmap>
#include <QTextDocument>

#include "beltnav/device/save_file.h"

namespace beltnav::widgets {

namespace {

bool failed(const QString& path, const QString& why, QString* error) {
    if (error)
        *error = QStringLiteral("cannot write %1: %2").arg(path, why);
    return false;
}

}  // namespace

QByteArray encodePng(const QImage& image, const QString& path, QString* error) {
    if (image.isNull()) {
        failed(path, QStringLiteral("the picture is empty"), error);
        return {};
    }
    QBuffer buffer;
    buffer.open(QIODevice::WriteOnly);
    QImageWriter writer(&buffer, "png");
    if (!writer.write(image)) {
        failed(path, writer.errorString(), error);
        return {};
    }
    return buffer.data();
}

bool savePng(const QImage& image, const QString& path, QString* error) {
    const QByteArray png = encodePng(image, path, error);
    return !png.isEmpty() && device::saveFile(path, png, error);
}

bool savePng(const QPixmap& pixmap, const QString& path, QString* error) {
    return savePng(pixmap.toImage(), path, error);
}

bool savePdf(QTextDocument& document, const QString& path, QString* error) {
    QBuffer buffer;
    buffer.open(QIODevice::WriteOnly);
    {
        QPdfWriter pdf(&buffer);
        pdf.setPageSize(QPageSize(QPageSize::A4));
        pdf.setResolution(1200);
        document.print(&pdf);
    }  // the PDF is finished when its writer goes
    if (buffer.data().isEmpty())
        return failed(path, QStringLiteral("the document could not be printed"), error);
    return device::saveFile(path, buffer.data(), error);
}

}  // namespace beltnav::widgets
