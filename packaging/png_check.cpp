// beltnav-png-check: decides whether a PNG is a real, non-blank picture (the packaging test's
// check on the installed program's screenshot). Usage: png_check FILE MIN_WIDTH MIN_HEIGHT
// Prints the size, the number of distinct colours and the share of the most common colour;
// fails when the file is not a PNG, is smaller than asked, or is (nearly) one flat colour.
#include <QHash>
#include <QImage>
#include <QImageReader>
#include <algorithm>
#include <cstdio>

int main(int argc, char** argv) {
    // Decoding a PNG needs no application object (and so no platform plugin).
    QStringList args;
    for (int i = 0; i < argc; ++i) {
        args << QString::fromLocal8Bit(argv[i]);
    }
    if (args.size() != 4) {
        std::fprintf(stderr, "usage: png_check FILE MIN_WIDTH MIN_HEIGHT\n");
        return 2;
    }
    QImageReader reader(args.at(1));
    if (reader.format() != "png") {
        std::fprintf(stderr, "png_check: %s is not a PNG (format '%s')\n", qPrintable(args.at(1)),
                     reader.format().constData());
        return 1;
    }
    const QImage image = reader.read().convertToFormat(QImage::Format_RGB32);
    if (image.isNull()) {
        std::fprintf(stderr, "png_check: cannot decode %s: %s\n", qPrintable(args.at(1)),
                     qPrintable(reader.errorString()));
        return 1;
    }
    QHash<QRgb, qint64> counts;
    for (int y = 0; y < image.height(); ++y) {
        const auto* line = reinterpret_cast<const QRgb*>(image.constScanLine(y));
        for (int x = 0; x < image.width(); ++x) {
            ++counts[line[x]];
        }
    }
    qint64 most = 0;
    for (auto it = counts.cbegin(); it != counts.cend(); ++it) {
        most = std::max(most, it.value());
    }
    const double pixels = static_cast<double>(image.width()) * image.height();
    const double flat_share = static_cast<double>(most) / pixels;
    std::printf("%dx%d, %lld colours, most common colour %.1f %% of the pixels\n", image.width(),
                image.height(), static_cast<long long>(counts.size()), 100.0 * flat_share);
    if (image.width() < args.at(2).toInt() || image.height() < args.at(3).toInt()) {
        std::fprintf(stderr, "png_check: smaller than %sx%s\n", qPrintable(args.at(2)),
                     qPrintable(args.at(3)));
        return 1;
    }
    // A window with text, frames and plots has hundreds of colours (antialiasing) and no single
    // colour covering almost everything; a blank or failed grab has a handful.
    if (counts.size() < 32 || flat_share > 0.97) {
        std::fprintf(stderr, "png_check: looks blank\n");
        return 1;
    }
    return 0;
}
