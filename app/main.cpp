// beltnav: the workstation's entry point. Parses the command line, builds the window through
// Workstation, and supports --screenshot/--quit-after for documentation and smoke tests.
#include <QApplication>
#include <QCommandLineParser>
#include <QCoreApplication>
#include <QDir>
#include <QFileInfo>
#include <QTimer>
#include <cstdio>
#include <cstdlib>
#include <string_view>

#include "workstation.h"

namespace {

void setNames() {
    QCoreApplication::setApplicationName(QStringLiteral("beltnav"));
    QCoreApplication::setOrganizationName(QStringLiteral("beltnav"));
    QCoreApplication::setApplicationVersion(QStringLiteral(BELTNAV_VERSION));
}

/// The workstation's command line; the options are added to `parser` on construction.
struct CommandLine {
    explicit CommandLine(QCommandLineParser& parser) {
        parser.setApplicationDescription(
            QStringLiteral("Pedestrian dead reckoning workstation for a belt-worn IMU."));
        parser.addHelpOption();
        parser.addVersionOption();
        parser.addOptions({port, virtual_module, replay, page, screenshot, quit_after, welcome});
    }
    const QCommandLineOption port{
        {QStringLiteral("p"), QStringLiteral("port")},
        QStringLiteral("Connect to the belt module on this serial path (rfcomm, USB, pty)."),
        QStringLiteral("PATH")};
    const QCommandLineOption virtual_module{QStringLiteral("virtual"),
                                            QStringLiteral("Use the virtual belt module.")};
    const QCommandLineOption replay{QStringLiteral("replay"),
                                    QStringLiteral("Open a recording and replay it."),
                                    QStringLiteral("FILE")};
    const QCommandLineOption page{QStringLiteral("page"),
                                  QStringLiteral("Start on a page: calibrate or walk."),
                                  QStringLiteral("NAME")};
    const QCommandLineOption screenshot{QStringLiteral("screenshot"),
                                        QStringLiteral("Save the main window to a PNG and exit."),
                                        QStringLiteral("FILE")};
    const QCommandLineOption quit_after{QStringLiteral("quit-after"),
                                        QStringLiteral("Exit after this many seconds."),
                                        QStringLiteral("SECONDS")};
    const QCommandLineOption welcome{
        QStringLiteral("welcome"),
        QStringLiteral("Show the welcome panel even under --screenshot or after \"Don't show "
                       "again\".")};
};

}  // namespace

int main(int argc, char** argv) {
    // --help and --version answer on a terminal with no display (ssh into a field laptop, a
    // headless box): QApplication would abort for want of a platform before the parser saw
    // them. A QCoreApplication needs none; process() prints and exits.
    for (int i = 1; i < argc; ++i) {
        const std::string_view arg = argv[i];
        if (arg == "-h" || arg == "--help" || arg == "-v" || arg == "--version") {
            QCoreApplication core(argc, argv);
            setNames();
            QCommandLineParser parser;
            const CommandLine options(parser);
            parser.process(core);
            break;  // not reached: --help and --version exit, a bad option too
        }
    }

    // With no display to open a window on, Qt aborts (a core dump and a message about
    // plugins). Said plainly instead, with the ways that do work.
    const auto unset = [](const char* name) {
        const char* v = std::getenv(name);
        return v == nullptr || *v == '\0';
    };
    bool platform_arg = false;
    for (int i = 1; i < argc; ++i)
        platform_arg = platform_arg || std::string_view(argv[i]) == "-platform";
    if (unset("DISPLAY") && unset("WAYLAND_DISPLAY") && unset("QT_QPA_PLATFORM") && !platform_arg) {
        std::fprintf(stderr,
                     "beltnav: no display to open the window on (DISPLAY and WAYLAND_DISPLAY "
                     "are not set). Start it from a desktop session, or without a screen with "
                     "QT_QPA_PLATFORM=offscreen; beltnav-cli tracks and calibrates without "
                     "one.\n");
        return 1;
    }

    QApplication app(argc, argv);
    setNames();
    QGuiApplication::setDesktopFileName(QStringLiteral(BELTNAV_APP_ID));
    QCommandLineParser parser;
    const CommandLine cl(parser);
    parser.process(app);

    beltnav::app::Workstation::Options options;
    options.port = parser.value(cl.port);
    options.force_virtual = parser.isSet(cl.virtual_module);
    options.replay = parser.value(cl.replay);
    options.page = parser.value(cl.page);
    if (!options.page.isEmpty() && options.page != QLatin1String("calibrate") &&
        options.page != QLatin1String("walk")) {
        std::fprintf(stderr, "beltnav: --page is calibrate or walk, not \"%s\"\n",
                     qPrintable(options.page));
        return 2;
    }
    const QString shot = parser.value(cl.screenshot);
    // The welcome is a panel, never a modal dialog: nothing waits for it. Screenshots for
    // documents leave it out unless asked for.
    options.welcome = shot.isEmpty();
    beltnav::app::Workstation workstation(options);
    if (parser.isSet(cl.welcome))
        workstation.showWelcome();
    workstation.show();

    double quit_after_s = -1.0;
    if (parser.isSet(cl.quit_after)) {
        bool ok = false;
        quit_after_s = parser.value(cl.quit_after).toDouble(&ok);
        if (!ok || quit_after_s < 0.0) {
            std::fprintf(stderr, "beltnav: --quit-after needs a number of seconds\n");
            return 2;
        }
    } else if (!shot.isEmpty()) {
        quit_after_s = 2.0;
    }
    int exit_code = 0;
    if (quit_after_s >= 0.0) {
        QTimer::singleShot(static_cast<int>(quit_after_s * 1000.0), &app, [&] {
            if (!shot.isEmpty()) {
                if (!workstation.saveScreenshot(shot)) {
                    std::fprintf(stderr, "beltnav: cannot write screenshot %s\n",
                                 qPrintable(QDir::toNativeSeparators(shot)));
                    exit_code = 1;
                } else {
                    std::printf("%s\n", qPrintable(QFileInfo(shot).absoluteFilePath()));
                }
            }
            QApplication::exit(exit_code);
        });
    }
    const int rc = QApplication::exec();
    return exit_code != 0 ? exit_code : rc;
}
