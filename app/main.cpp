// beltnav: the workstation's entry point. Parses the command line, builds the window through
// Workstation, and supports --screenshot/--quit-after for documentation and smoke tests.
#include <QApplication>
#include <QCommandLineParser>
#include <QDir>
#include <QFileInfo>
#include <QTimer>
#include <cstdio>

#include "workstation.h"

int main(int argc, char** argv) {
    QApplication app(argc, argv);
    QApplication::setApplicationName(QStringLiteral("beltnav"));
    QApplication::setOrganizationName(QStringLiteral("beltnav"));
    QApplication::setApplicationVersion(QStringLiteral(BELTNAV_VERSION));
    QGuiApplication::setDesktopFileName(QStringLiteral(BELTNAV_APP_ID));

    QCommandLineParser parser;
    parser.setApplicationDescription(
        QStringLiteral("Pedestrian dead reckoning workstation for a belt-worn IMU."));
    parser.addHelpOption();
    parser.addVersionOption();
    const QCommandLineOption port_opt(
        {QStringLiteral("p"), QStringLiteral("port")},
        QStringLiteral("Connect to the belt module on this serial path (rfcomm, USB, pty)."),
        QStringLiteral("PATH"));
    const QCommandLineOption virtual_opt(QStringLiteral("virtual"),
                                         QStringLiteral("Use the virtual belt module."));
    const QCommandLineOption replay_opt(QStringLiteral("replay"),
                                        QStringLiteral("Open a recording and replay it."),
                                        QStringLiteral("FILE"));
    const QCommandLineOption page_opt(QStringLiteral("page"),
                                      QStringLiteral("Start on a page: calibrate or walk."),
                                      QStringLiteral("NAME"));
    const QCommandLineOption shot_opt(QStringLiteral("screenshot"),
                                      QStringLiteral("Save the main window to a PNG and exit."),
                                      QStringLiteral("FILE"));
    const QCommandLineOption quit_opt(QStringLiteral("quit-after"),
                                      QStringLiteral("Exit after this many seconds."),
                                      QStringLiteral("SECONDS"));
    const QCommandLineOption welcome_opt(
        QStringLiteral("welcome"),
        QStringLiteral("Show the welcome panel even under --screenshot or after \"Don't show "
                       "again\"."));
    parser.addOptions(
        {port_opt, virtual_opt, replay_opt, page_opt, shot_opt, quit_opt, welcome_opt});
    parser.process(app);

    beltnav::app::Workstation::Options options;
    options.port = parser.value(port_opt);
    options.force_virtual = parser.isSet(virtual_opt);
    options.replay = parser.value(replay_opt);
    options.page = parser.value(page_opt);
    const QString shot = parser.value(shot_opt);
    // The welcome is a panel, never a modal dialog: nothing waits for it. Screenshots for
    // documents leave it out unless asked for.
    options.welcome = shot.isEmpty();
    beltnav::app::Workstation workstation(options);
    if (parser.isSet(welcome_opt))
        workstation.showWelcome();
    workstation.show();

    double quit_after_s = -1.0;
    if (parser.isSet(quit_opt)) {
        bool ok = false;
        quit_after_s = parser.value(quit_opt).toDouble(&ok);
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
