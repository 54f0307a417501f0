// SerialTransport over a pty pair made here (the test plays the module on the master side):
// 10 s of 100 Hz samples arrive without a gap, closing the master is a link loss within 1 s,
// and a new pty behind the same symlink is reconnected to and the stream resumes.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <QDir>
#include <QElapsedTimer>
#include <QFile>
#include <QSignalSpy>
#include <QTemporaryDir>
#include <QTest>
#include <QTimer>
#include <cstdlib>

#include "beltnav/device/device_link.h"
#include "beltnav/device/frame_encoder.h"
#include "beltnav/device/serial_ports.h"
#include "beltnav/device/serial_transport.h"
#include "test_support.h"

using namespace beltnav::device;

namespace {

// Opens a pty master; returns its fd and the slave's path (-1 on failure).
int openMaster(QString& slave_path) {
    const int fd = ::posix_openpt(O_RDWR | O_NOCTTY);
    if (fd < 0)
        return -1;
    if (::grantpt(fd) != 0 || ::unlockpt(fd) != 0) {
        ::close(fd);
        return -1;
    }
    slave_path = QString::fromLocal8Bit(::ptsname(fd));
    return fd;
}

bool pointLink(const QString& link, const QString& target) {
    QFile::remove(link);
    return QFile::link(target, link);
}

SampleFrame sampleAt(std::uint32_t k) {
    SampleFrame s;
    s.sequence = k;
    s.device_time_us = 10'000ull * k;
    s.accel_lsb[2] = 250;
    s.gyro_lsb[0] = static_cast<std::int16_t>(k % 1000);
    s.temperature_lsb = -13200;
    return s;
}

// Writes samples [from, to) into the master at `rate_hz`, in real time.
void stream(int master, std::uint32_t from, std::uint32_t to, double rate_hz) {
    const FrameEncoder enc;
    QElapsedTimer clock;
    clock.start();
    for (std::uint32_t k = from; k < to; ++k) {
        const double due_ms = 1000.0 * (k - from) / rate_hz;
        while (static_cast<double>(clock.elapsed()) < due_ms)
            QTest::qWait(1);  // the transport reads in this event loop
        std::uint8_t frame[kMaxFrameBytes];
        const std::size_t n = enc.encode(sampleAt(k), frame);
        QVERIFY(::write(master, frame, n) == static_cast<ssize_t>(n));
    }
}

// A child process in a session of its own whose controlling terminal `slave` is, as a shell's
// pty is. It lives until end() or the end of the scope, so a failed check leaves no process
// behind holding the test's output open.
class HeldTerminal {
  public:
    explicit HeldTerminal(const QString& slave) {
        int ready[2];
        if (::pipe(ready) != 0)
            return;
        const QByteArray path = QFile::encodeName(slave);
        pid_ = ::fork();
        if (pid_ == 0) {  // only async-signal-safe calls here
            ::close(ready[0]);
            for (int fd = 0; fd <= 2; ++fd)  // not the test's output
                ::close(fd);
            ::setsid();
            const int fd = ::open(path.constData(), O_RDWR);  // no O_NOCTTY: it is the ctty
            const char ok = fd >= 0 ? 'y' : 'n';
            (void)!::write(ready[1], &ok, 1);
            for (;;)
                ::pause();
        }
        ::close(ready[1]);
        char ok = 'n';
        if (pid_ > 0 && (::read(ready[0], &ok, 1) != 1 || ok != 'y'))
            end();
        ::close(ready[0]);
    }
    ~HeldTerminal() { end(); }
    HeldTerminal(const HeldTerminal&) = delete;
    HeldTerminal& operator=(const HeldTerminal&) = delete;
    pid_t pid() const { return pid_; }
    void end() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            ::waitpid(pid_, nullptr, 0);
        }
        pid_ = -1;
    }

  private:
    pid_t pid_ = -1;
};

}  // namespace

class TestSerialTransport : public QObject {
    Q_OBJECT
  private slots:
    void streamLossAndReconnectThroughASymlink() {
        QTemporaryDir dir;
        const QString link_path = dir.filePath(QStringLiteral("belt0"));
        QString slave;
        int master = openMaster(slave);
        QVERIFY(master >= 0);
        QVERIFY(pointLink(link_path, slave));

        SerialTransportSettings settings;
        settings.path = link_path;
        settings.reconnect_initial_ms = 100;
        settings.reconnect_max_ms = 400;
        SerialTransport serial(settings);
        DeviceLink link;
        link.setTransport(&serial);
        serial.open();
        QCOMPARE(serial.state(), Transport::State::Open);

        stream(master, 0, 1000, 100.0);  // 10 s at 100 Hz
        QTRY_COMPARE_WITH_TIMEOUT(link.samples().size(), std::size_t{1000}, 2000);
        LinkHealth h = link.health();
        QCOMPARE(h.samples_lost, 0u);
        QCOMPARE(h.crc_errors, 0u);
        QCOMPARE(h.bytes_skipped, 0u);
        for (std::uint32_t k = 0; k < 1000; ++k)
            QCOMPARE(link.samples()[k].sequence, k);
        BELTNAV_COMPARE_NEAR(h.rate_device_hz, 100.0, 1e-6);
        qInfo("arrival rate %.1f Hz over the last second", h.rate_arrival_hz);

        // The module goes away: reported as a link loss well before the 2 s silence watchdog.
        QSignalSpy lost(&serial, &Transport::linkLost);
        ::close(master);
        QTRY_COMPARE_WITH_TIMEOUT(lost.count(), 1, 1000);
        QCOMPARE(serial.diagnostics().losses_on_error, 1);
        QCOMPARE(serial.diagnostics().losses_on_silence, 0);
        QCOMPARE(serial.state(), Transport::State::Reconnecting);
        qInfo("loss reported as: %s", qPrintable(lost[0][0].toString()));
        // Said as what happened, not with the stale errno Qt's read error carries ("No such
        // file or directory", "Inappropriate ioctl for device").
        QCOMPARE(lost[0][0].toString(),
                 link_path + QStringLiteral(": link lost (nothing more to read: the module's side "
                                            "closed the port or the device went away)"));

        // Retries fail while the symlink points at nothing; then a new module appears there.
        // (The link is pointed away from the old pty: its number is free once the transport
        // closes it, and a pty opened meanwhile by another test may get it.)
        QVERIFY(pointLink(link_path, dir.filePath(QStringLiteral("no-module"))));
        // Two failed retries (the first open is one attempt), however busy the machine is:
        // 100 + 200 ms of backoff, waited for rather than slept through.
        QTRY_VERIFY_WITH_TIMEOUT(serial.diagnostics().open_attempts >= 3, 3000);
        QCOMPARE(serial.state(), Transport::State::Reconnecting);
        master = openMaster(slave);
        QVERIFY(master >= 0);
        QVERIFY(pointLink(link_path, slave));
        QTRY_COMPARE_WITH_TIMEOUT(serial.state(), Transport::State::Open, 2000);
        QCOMPARE(serial.reconnects(), 1);

        // The module kept counting while away: 100 samples are lost, the rest resume.
        stream(master, 1100, 1300, 100.0);
        QTRY_COMPARE_WITH_TIMEOUT(link.samples().size(), std::size_t{1200}, 2000);
        h = link.health();
        QCOMPARE(h.samples_lost, 100u);
        QCOMPARE(h.link_losses, 1u);
        QCOMPARE(h.reconnects, 1);
        QCOMPARE(link.samples()[1000].sequence, 1100u);
        QCOMPARE(link.samples()[1000].raw.t_s, 11.0);

        // Host commands reach the module side.
        link.getInfo();
        ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
        QByteArray got;
        auto drain = [&] {
            char buf[64];
            for (ssize_t n; (n = ::read(master, buf, sizeof buf)) > 0;)
                got.append(buf, n);
            return got.size();
        };
        const std::vector<std::uint8_t> expected = FrameEncoder().frame(GetInfo{});
        QTRY_VERIFY_WITH_TIMEOUT(drain() >= 8, 1000);
        QCOMPARE(got, QByteArray(reinterpret_cast<const char*>(expected.data()), 8));
        serial.close();
        QCOMPARE(serial.state(), Transport::State::Closed);
        ::close(master);
    }

    void silenceWatchdog() {
        QString slave;
        const int master = openMaster(slave);
        QVERIFY(master >= 0);
        SerialTransportSettings settings;
        settings.path = slave;
        settings.silence_timeout_ms = 300;
        settings.reconnect = false;
        SerialTransport serial(settings);
        QSignalSpy lost(&serial, &Transport::linkLost);
        serial.open();
        QCOMPARE(serial.state(), Transport::State::Open);
        QTest::qWait(500);
        QCOMPARE(lost.count(), 0);  // silent before any byte: an idle module, not a loss
        stream(master, 0, 5, 1000.0);
        QTRY_COMPARE_WITH_TIMEOUT(lost.count(), 1, 2000);
        QCOMPARE(serial.diagnostics().losses_on_silence, 1);
        QCOMPARE(serial.state(), Transport::State::Failed);
        ::close(master);
    }

    // A port that comes back without its module (the pty reopens, nothing is written) is lost
    // again after the timeout and retried, instead of sitting open at 0 Hz. A fresh open() is
    // a new connection: there an idle module is not a loss until it has spoken.
    void aReconnectionThatStaysSilentIsLostAgain() {
        QTemporaryDir dir;
        const QString link_path = dir.filePath(QStringLiteral("belt0"));
        QString slave;
        int master = openMaster(slave);
        QVERIFY(master >= 0);
        QVERIFY(pointLink(link_path, slave));
        SerialTransportSettings settings;
        settings.path = link_path;
        settings.silence_timeout_ms = 300;
        settings.reconnect_initial_ms = 50;
        settings.reconnect_max_ms = 100;
        SerialTransport serial(settings);
        QSignalSpy lost(&serial, &Transport::linkLost);
        serial.open();
        stream(master, 0, 5, 1000.0);
        QTRY_COMPARE_WITH_TIMEOUT(serial.diagnostics().bytes_read > 0, true, 2000);
        QVERIFY(pointLink(link_path, dir.filePath(QStringLiteral("no-module"))));
        ::close(master);
        QTRY_COMPARE_WITH_TIMEOUT(lost.count(), 1, 1000);
        QCOMPARE(serial.diagnostics().losses_on_error, 1);

        master = openMaster(slave);  // the port is back; the module is not
        QVERIFY(master >= 0);
        QVERIFY(pointLink(link_path, slave));
        QTRY_COMPARE_WITH_TIMEOUT(serial.reconnects(), 1, 2000);
        QTRY_COMPARE_WITH_TIMEOUT(lost.count(), 2, 2000);
        QCOMPARE(serial.diagnostics().losses_on_silence, 1);
        QCOMPARE(lost[1][0].toString(), link_path + QStringLiteral(": no data for 300 ms"));
        QCOMPARE(serial.state(), Transport::State::Reconnecting);

        // Connect again by request and ask for the stream: silent from the start, it stays
        // open (as at the first open: an idle module is no lost one).
        serial.close();
        serial.open();
        QCOMPARE(serial.state(), Transport::State::Open);
        serial.setStreamingExpected(true);
        QTest::qWait(600);
        QCOMPARE(lost.count(), 2);
        QCOMPARE(serial.state(), Transport::State::Open);
        serial.close();
        ::close(master);
    }

    // A terminal in use (a shell's pty, a getty's console) is never a module: opening it would
    // read the other program's keystrokes and write frames into it. A dead simulator's
    // /dev/pts/N is soon a new terminal's, so this is asked at every open, reconnections too.
    void aTerminalInUseIsNoModule() {
        QString terminal;
        const int terminal_master = openMaster(terminal);
        QVERIFY(terminal_master >= 0);
        HeldTerminal held(terminal);
        const pid_t shell = held.pid();
        QVERIFY(shell > 0);
        const auto user = terminalUser(terminal);
        QVERIFY(user.has_value());
        QCOMPARE(user->pid, qint64{shell});
        {
            SerialTransportSettings settings;
            settings.path = terminal;
            SerialTransport serial(settings);
            serial.open();
            QCOMPARE(serial.state(), Transport::State::Failed);
            QVERIFY2(
                serial.lastError().startsWith(QStringLiteral("%1: is the terminal of process %2 (")
                                                  .arg(terminal)
                                                  .arg(shell)) &&
                    serial.lastError().contains(QStringLiteral("not a module")),
                qPrintable(serial.lastError()));
        }

        // The module's pty goes away and its link is pointed at the terminal: the retries
        // refuse it and keep trying; once it is no terminal, the transport reconnects.
        QTemporaryDir dir;
        const QString link_path = dir.filePath(QStringLiteral("belt0"));
        QString slave;
        const int master = openMaster(slave);
        QVERIFY(master >= 0);
        QVERIFY(!terminalUser(slave).has_value());
        QVERIFY(pointLink(link_path, slave));
        SerialTransportSettings settings;
        settings.path = link_path;
        settings.reconnect_initial_ms = 50;
        settings.reconnect_max_ms = 100;
        SerialTransport serial(settings);
        serial.open();
        QCOMPARE(serial.state(), Transport::State::Open);
        stream(master, 0, 5, 1000.0);
        QTRY_VERIFY_WITH_TIMEOUT(serial.diagnostics().bytes_read > 0, 2000);
        QVERIFY(pointLink(link_path, terminal));
        ::close(master);
        QTRY_COMPARE_WITH_TIMEOUT(serial.state(), Transport::State::Reconnecting, 1000);
        const int attempts = serial.diagnostics().open_attempts;
        QTRY_VERIFY_WITH_TIMEOUT(serial.diagnostics().open_attempts >= attempts + 2, 2000);
        QCOMPARE(serial.state(), Transport::State::Reconnecting);
        QVERIFY2(serial.lastError().contains(QStringLiteral("is the terminal of process")),
                 qPrintable(serial.lastError()));
        held.end();
        QVERIFY(!terminalUser(terminal).has_value());
        QTRY_COMPARE_WITH_TIMEOUT(serial.state(), Transport::State::Open, 2000);
        QCOMPARE(serial.reconnects(), 1);
        serial.close();
        ::close(terminal_master);
    }

    // The /proc reading: the lowest pid whose tty_nr is the device's, a name with spaces and
    // ')' kept whole; processes without a terminal (0) or with another one do not count.
    void terminalUserReadsProc() {
        QTemporaryDir proc;
        // /dev/null is character device 1:3, which the kernel writes as tty_nr 259.
        const auto write = [&](const char* pid, const QByteArray& line) {
            QVERIFY(QDir(proc.path()).mkpath(QString::fromLatin1(pid)));
            QFile f(proc.filePath(QString::fromLatin1(pid) + QStringLiteral("/stat")));
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write(line);
        };
        write("8", "8 (a) b) S 1 8 8 259 8 4194560 0 0\n");
        write("7", "7 (agetty) S 1 7 7 259 7 4194560 0 0\n");
        write("3", "3 (kthreadd) S 0 0 0 0 -1 2129984 0 0\n");
        write("4", "4 (bash) S 1 4 4 34816 4 4194560 0 0\n");
        write("self", "4 (bash) S 1 4 4 259 4 4194560 0 0\n");
        const auto user = terminalUser(QStringLiteral("/dev/null"), proc.path());
        QVERIFY(user.has_value());
        QCOMPARE(user->pid, qint64{7});
        QCOMPARE(user->command, QStringLiteral("agetty"));
        // A bare name is the port in /dev, as QSerialPort opens it.
        const auto bare = terminalUser(QStringLiteral("null"), proc.path());
        QVERIFY(bare.has_value());
        QCOMPARE(bare->pid, qint64{7});
        QFile::remove(proc.filePath(QStringLiteral("7/stat")));
        const auto next = terminalUser(QStringLiteral("/dev/null"), proc.path());
        QVERIFY(next.has_value());
        QCOMPARE(next->pid, qint64{8});
        QCOMPARE(next->command, QStringLiteral("a) b"));
        QVERIFY(!terminalUser(proc.path(), proc.path()).has_value());  // no character device
    }

    // A module told to stop streaming is silent by request: no loss, no reconnect. Asked to
    // stream again and still silent, it is lost after the timeout.
    void silenceAfterStopStreamingIsNoLoss() {
        QString slave;
        const int master = openMaster(slave);
        QVERIFY(master >= 0);
        SerialTransportSettings settings;
        settings.path = slave;
        settings.silence_timeout_ms = 300;
        SerialTransport serial(settings);
        DeviceLink link;
        link.setTransport(&serial);
        QSignalSpy lost(&serial, &Transport::linkLost);
        serial.open();
        QCOMPARE(serial.state(), Transport::State::Open);
        stream(master, 0, 20, 1000.0);
        QTRY_COMPARE_WITH_TIMEOUT(link.sampleCount(), std::size_t{20}, 2000);
        link.stopStreaming();
        QTest::qWait(1000);  // more than three timeouts
        QCOMPARE(lost.count(), 0);
        QCOMPARE(serial.diagnostics().losses_on_silence, 0);
        QCOMPARE(serial.state(), Transport::State::Open);
        QCOMPARE(serial.diagnostics().open_attempts, 1);
        link.startStreaming();
        QTRY_COMPARE_WITH_TIMEOUT(lost.count(), 1, 2000);
        QCOMPARE(serial.diagnostics().losses_on_silence, 1);
        serial.close();
        ::close(master);
    }

    void badPathFailsFast() {
        SerialTransportSettings settings;
        settings.path = QStringLiteral("/nonexistent/ttyBELT");
        SerialTransport serial(settings);
        QSignalSpy errors(&serial, &Transport::errorOccurred);
        serial.open();
        QCOMPARE(serial.state(), Transport::State::Failed);
        QCOMPARE(errors.count(), 1);
        QVERIFY(serial.lastError().contains(settings.path));
        // The line says what to do about it, not only what the system said.
        QVERIFY2(serial.lastError().contains(QStringLiteral("rfcomm bind /dev/rfcomm0 ADDRESS")),
                 qPrintable(serial.lastError()));
        // A refused port (root is never refused, so not opened here): the dialout group.
        QVERIFY(openFailureHint(QSerialPort::PermissionError)
                    .contains(QStringLiteral("sudo adduser $USER dialout")));
        QVERIFY(openFailureHint(QSerialPort::NoError).isEmpty());
    }

    // A path that is no serial port (a file, a directory, /dev/null) fails and says so in
    // words an operator can act on: it read "Inappropriate ioctl for device".
    void aPathThatIsNoSerialPortSaysSo() {
        QTemporaryDir dir;
        const QString file = dir.filePath(QStringLiteral("ttyBELT"));
        {
            QFile f(file);
            QVERIFY(f.open(QIODevice::WriteOnly));
            f.write("hello");
        }
        for (const QString& path : {file, dir.path(), QStringLiteral("/dev/null")}) {
            SerialTransportSettings settings;
            settings.path = path;
            SerialTransport serial(settings);
            serial.open();
            QCOMPARE(serial.state(), Transport::State::Failed);
            QVERIFY2(serial.lastError().startsWith(path + QStringLiteral(": ")) &&
                         serial.lastError().contains(QStringLiteral("not a serial port")),
                     qPrintable(serial.lastError()));
        }
    }

    void portListIncludesRfcomm() {
        QTemporaryDir dir;
        QFile f(dir.filePath(QStringLiteral("rfcomm3")));
        QVERIFY(f.open(QIODevice::WriteOnly));
        f.close();
        const auto ports = availableSerialPorts(dir.path());
        const auto it = std::find_if(ports.begin(), ports.end(), [&](const SerialPortEntry& e) {
            return e.path == dir.filePath(QStringLiteral("rfcomm3"));
        });
        QVERIFY(it != ports.end());
        QVERIFY(!it->listed_by_qt);
        QVERIFY(it->description.contains(QStringLiteral("rfcomm")));
    }

    // A remembered port is reconnected to at start when it is a listed one, named as the
    // operator typed it: the listed path, a symlink to it (how /dev/serial/by-id names an
    // adapter), a bare name in /dev. Not a link to something unlisted, a removed adapter's
    // dangling link, or nothing at all. Typed links used to fall back to the virtual module.
    void rememberedPortsMatchTheList() {
        QTemporaryDir dir;
        const QString tty = dir.filePath(QStringLiteral("ttyUSB7"));
        const QString other = dir.filePath(QStringLiteral("notes.txt"));
        for (const QString& p : {tty, other}) {
            QFile f(p);
            QVERIFY(f.open(QIODevice::WriteOnly));
        }
        QVERIFY(QDir().mkpath(dir.filePath(QStringLiteral("by-id"))));
        const QString by_id = dir.filePath(QStringLiteral("by-id/usb-FTDI_FT232R-if00-port0"));
        QVERIFY(QFile::link(tty, by_id));
        const QString to_other = dir.filePath(QStringLiteral("by-id/usb-other"));
        QVERIFY(QFile::link(other, to_other));
        const QString dangling = dir.filePath(QStringLiteral("by-id/usb-unplugged"));
        QVERIFY(QFile::link(dir.filePath(QStringLiteral("ttyUSB9")), dangling));
        const std::vector<SerialPortEntry> ports = {{tty, QStringLiteral("FT232R"), true}};
        QVERIFY(isListedPort(tty, ports));
        QVERIFY(isListedPort(by_id, ports));
        QVERIFY(!isListedPort(to_other, ports));
        QVERIFY(!isListedPort(dangling, ports));
        QVERIFY(!isListedPort(other, ports));
        QVERIFY(!isListedPort(QString(), ports));
        QVERIFY(isListedPort(QStringLiteral("ttyUSB0"),
                             {{QStringLiteral("/dev/ttyUSB0"), QString(), true}}));

        // Two names of one device are one port, whichever way round; two devices are two.
        QVERIFY(samePort(tty, by_id));
        QVERIFY(samePort(by_id, tty));
        QVERIFY(!samePort(tty, to_other));
        QVERIFY(!samePort(by_id, dangling));
        QVERIFY(samePort(dangling, dangling));  // not there: compared as written
        QVERIFY(samePort(QStringLiteral("ttyUSB0"), QStringLiteral("/dev/ttyUSB0")));
        QVERIFY(!samePort(QStringLiteral("ttyUSB0"), QStringLiteral("/dev/ttyUSB1")));
        QVERIFY(!samePort(QString(), QStringLiteral("/dev")));
    }
};

QTEST_GUILESS_MAIN(TestSerialTransport)
#include "test_serial_transport.moc"
