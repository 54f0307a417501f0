// beltnav-sim: the virtual belt module behind a pseudo-terminal, so beltnav (or any serial
// tool) talks to it as to a real module. Prints the pty path on the first stdout line, answers
// the protocol's commands, streams one scenario in real time from the host's StartStreaming,
// keeps serving across the far side closing and reopening, and exits cleanly on SIGINT/SIGTERM.
#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <QCommandLineParser>
#include <QCoreApplication>
#include <QFile>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "beltnav/device/scenario.h"
#include "beltnav/device/sim_commands.h"
#include "beltnav/device/transmit_queue.h"
#include "beltnav/device/truth.h"
#include "beltnav/device/virtual_module.h"

using namespace beltnav::device;

namespace {

volatile std::sig_atomic_t g_stop = 0;

extern "C" void onStopSignal(int) {
    g_stop = 1;
}

double monotonic_s() {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<double>(ts.tv_sec) + static_cast<double>(ts.tv_nsec) * 1e-9;
}

void sleep_s(double s) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(s);
    ts.tv_nsec = static_cast<long>((s - static_cast<double>(ts.tv_sec)) * 1e9);
    nanosleep(&ts, nullptr);
}

int fail(const QString& message) {
    std::fprintf(stderr, "beltnav-sim: %s\n", qPrintable(message));
    return 2;
}

// The master side of a pty whose slave is in raw mode (termios survive the slave's closes).
struct Pty {
    int master = -1;
    std::string slave_path;

    bool open(QString* error) {
        master = posix_openpt(O_RDWR | O_NOCTTY);
        if (master < 0 || grantpt(master) != 0 || unlockpt(master) != 0) {
            *error = QStringLiteral("cannot create a pty: %1")
                         .arg(QString::fromLocal8Bit(std::strerror(errno)));
            return false;
        }
        const char* name = ptsname(master);
        if (name == nullptr) {
            *error = QStringLiteral("ptsname failed");
            return false;
        }
        slave_path = name;
        const int slave = ::open(name, O_RDWR | O_NOCTTY);
        if (slave < 0) {
            *error = QStringLiteral("cannot open %1").arg(QString::fromStdString(slave_path));
            return false;
        }
        termios tio{};
        tcgetattr(slave, &tio);
        cfmakeraw(&tio);
        cfsetispeed(&tio, B115200);
        cfsetospeed(&tio, B115200);
        tcsetattr(slave, TCSANOW, &tio);
        ::close(slave);
        fcntl(master, F_SETFL, fcntl(master, F_GETFL) | O_NONBLOCK);
        return true;
    }
    ~Pty() {
        if (master >= 0) {
            ::close(master);
        }
    }
};

// A symlink to the pty, replaced atomically so a reconnecting host finds the new one.
bool linkTo(const std::string& target, const QString& link, QString* error) {
    const QByteArray path = QFile::encodeName(link);
    struct stat st {};
    if (lstat(path.constData(), &st) == 0 && !S_ISLNK(st.st_mode)) {
        *error = QStringLiteral("%1 exists and is not a symlink").arg(link);
        return false;
    }
    const QByteArray temp = path + ".tmp-" + QByteArray::number(getpid());
    ::unlink(temp.constData());
    if (symlink(target.c_str(), temp.constData()) != 0 ||
        rename(temp.constData(), path.constData()) != 0) {
        *error = QStringLiteral("cannot create symlink %1: %2")
                     .arg(link, QString::fromLocal8Bit(std::strerror(errno)));
        ::unlink(temp.constData());
        return false;
    }
    return true;
}

// Removes the symlink only if it still points at our pty (a newer instance may own it).
void unlinkIfOurs(const std::string& target, const QString& link) {
    const QByteArray path = QFile::encodeName(link);
    char buf[512];
    const ssize_t n = readlink(path.constData(), buf, sizeof buf - 1);
    if (n > 0 && std::string(buf, static_cast<std::size_t>(n)) == target) {
        ::unlink(path.constData());
    }
}

// Empties the pty of what was written to it and not read (the bytes that were in it): the
// slave is opened a moment for that, as only its side can discard its input.
std::size_t flushPty(const std::string& slave_path) {
    const int fd = ::open(slave_path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
        return 0;
    }
    int waiting = 0;
    if (::ioctl(fd, FIONREAD, &waiting) != 0) {
        waiting = 0;
    }
    tcflush(fd, TCIFLUSH);
    ::close(fd);
    return waiting > 0 ? static_cast<std::size_t>(waiting) : 0;
}

// At the scenario's end with --exit-at-end: what the host has not read would go with the pty
// (the master's close hangs the slave up, which discards its input), the run's last samples
// and its ScenarioEnded event among it. Writes out the queue and waits until the host has read
// the pty's input, for at most `timeout_s`. Returns the bytes the host did not get.
std::size_t handOver(const Pty& pty, TransmitQueue& queue, double timeout_s) {
    const double end_s = monotonic_s() + timeout_s;
    while (!queue.pending().empty() && monotonic_s() < end_s) {
        const ssize_t n = ::write(pty.master, queue.pending().data(), queue.pending().size());
        if (n > 0) {
            queue.consume(static_cast<std::size_t>(n));
        } else if (n < 0 && errno != EAGAIN) {
            return queue.pending().size();  // EIO: the host left
        } else {
            pollfd p{pty.master, POLLOUT, 0};
            poll(&p, 1, 10);
        }
    }
    const int fd = ::open(pty.slave_path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK);
    if (fd < 0) {
        return queue.pending().size();
    }
    // The bytes written reach the slave's input through the kernel's flip buffer, a moment
    // later: it counts as read once it has held nothing for 200 ms.
    double empty_since_s = -1.0;
    while (monotonic_s() < end_s) {
        int waiting = 0;
        if (::ioctl(fd, FIONREAD, &waiting) != 0) {
            break;
        }
        const double now_s = monotonic_s();
        if (waiting > 0) {
            empty_since_s = -1.0;
        } else if (empty_since_s < 0.0) {
            empty_since_s = now_s;
        } else if (now_s - empty_since_s >= 0.2) {
            break;
        }
        sleep_s(0.005);
    }
    ::close(fd);
    return queue.pending().size() + flushPty(pty.slave_path);
}

}  // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("beltnav-sim"));
    QCoreApplication::setApplicationVersion(QStringLiteral(BELTNAV_VERSION));

    QCommandLineParser parser;
    parser.setApplicationDescription(QStringLiteral(
        "The virtual belt module on a pseudo-terminal. Prints the pty path on the first line\n"
        "of stdout, then serves the belt-module protocol (docs/protocol.md) in real time.\n"
        "The scenario starts with the host's first StartStreaming."));
    parser.addHelpOption();
    parser.addVersionOption();
    const QCommandLineOption scenario_opt(
        QStringLiteral("scenario"),
        QStringLiteral("still, poses, rate-table, walk-line, walk-rectangle or warmup."),
        QStringLiteral("name"), QStringLiteral("still"));
    const QCommandLineOption file_opt(QStringLiteral("scenario-file"),
                                      QStringLiteral("A scenario JSON file (docs/simulator.md)."),
                                      QStringLiteral("file"));
    const QCommandLineOption length_opt(
        QStringLiteral("length"),
        QStringLiteral("Walk length (m), or duration (s) of still/warmup, or of each pose or "
                       "rate step; 0 for the default."),
        QStringLiteral("value"), QStringLiteral("0"));
    const QCommandLineOption seed_opt(QStringLiteral("seed"),
                                      QStringLiteral("Unit and noise seed."), QStringLiteral("n"),
                                      QStringLiteral("1"));
    const QCommandLineOption rate_opt(QStringLiteral("rate"),
                                      QStringLiteral("Sample rate at power-up: 50, 100, 200."),
                                      QStringLiteral("hz"), QStringLiteral("100"));
    const QCommandLineOption errors_opt(QStringLiteral("errors"),
                                        QStringLiteral("Sensor errors: perfect or typical."),
                                        QStringLiteral("preset"), QStringLiteral("typical"));
    const QCommandLineOption loop_opt(QStringLiteral("loop"),
                                      QStringLiteral("Restart the scenario when it ends."));
    const QCommandLineOption exit_opt(QStringLiteral("exit-at-end"),
                                      QStringLiteral("Exit when the scenario ends."));
    const QCommandLineOption truth_opt(QStringLiteral("truth"),
                                       QStringLiteral("Write the ground truth JSON here."),
                                       QStringLiteral("file"));
    const QCommandLineOption link_opt(QStringLiteral("link-symlink"),
                                      QStringLiteral("Create a symlink to the pty here."),
                                      QStringLiteral("path"));
    parser.addOptions({scenario_opt, file_opt, length_opt, seed_opt, rate_opt, errors_opt, loop_opt,
                       exit_opt, truth_opt, link_opt});
    parser.process(app);

    VirtualModuleSettings settings;
    bool ok = false;
    settings.seed = parser.value(seed_opt).toULongLong(&ok);
    if (!ok) {
        return fail(QStringLiteral("--seed needs a non-negative integer"));
    }
    const uint rate = parser.value(rate_opt).toUInt(&ok);
    if (!ok || (rate != 50 && rate != 100 && rate != 200)) {
        return fail(QStringLiteral("--rate must be 50, 100 or 200"));
    }
    settings.rate_hz = static_cast<std::uint16_t>(rate);
    const QString errors = parser.value(errors_opt);
    if (errors == QLatin1String("perfect")) {
        settings.errors = SensorErrorSettings::perfect();
    } else if (errors != QLatin1String("typical")) {
        return fail(QStringLiteral("--errors must be perfect or typical"));
    }
    const double length = parser.value(length_opt).toDouble(&ok);
    if (!ok || !(length >= 0.0)) {
        return fail(QStringLiteral("--length must be a non-negative number"));
    }

    SimScenario id = SimScenario::Still;
    std::optional<Scenario> loaded;
    if (parser.isSet(file_opt)) {
        if (parser.isSet(length_opt)) {
            return fail(
                QStringLiteral("--length is for a named scenario; a scenario file gives "
                               "its own path and durations"));
        }
        Scenario s;
        QString error;
        if (!loadScenario(parser.value(file_opt), s, &error)) {
            return fail(QStringLiteral("%1: %2").arg(parser.value(file_opt), error));
        }
        // The file describes the unit; explicit flags still win.
        if (!parser.isSet(seed_opt)) {
            settings.seed = s.seed;
        }
        if (!parser.isSet(errors_opt)) {
            settings.errors = s.errors;
        }
        settings.unit_errors = s.unit_errors;
        // The file's sample loss is the module's link fault here (the simulator's own loss would
        // be reset by the module, which withholds samples as a lossy link does).
        settings.sample_loss_probability = s.errors.sample_loss_probability;
        // The module streams at 50, 100 or 200 Hz: a file's other rate is not taken silently.
        if (!parser.isSet(rate_opt)) {
            if (s.rate_hz != 50 && s.rate_hz != 100 && s.rate_hz != 200) {
                return fail(QStringLiteral("%1: rate_hz %2 is no rate of the belt module (50, 100 "
                                           "or 200 Hz); give --rate")
                                .arg(parser.value(file_opt))
                                .arg(s.rate_hz));
            }
            settings.rate_hz = static_cast<std::uint16_t>(s.rate_hz);
        }
        loaded = std::move(s);
        id = SimScenario::Loaded;
    } else {
        const auto named = simScenarioFromName(parser.value(scenario_opt).toStdString());
        if (!named || *named == SimScenario::Loaded) {
            return fail(QStringLiteral("unknown scenario %1").arg(parser.value(scenario_opt)));
        }
        id = *named;
    }
    settings.announce_at_power_up = false;  // nobody listens yet; GetInfo answers

    VirtualModule module(settings);
    if (loaded) {
        module.setLoadedScenario(*loaded);
    }
    const bool loop = parser.isSet(loop_opt);
    if (!module.runScenario(id, loop, length, true)) {
        return fail(QStringLiteral("the scenario cannot be run: %1").arg(module.scenarioError()));
    }
    const QString truth_path = parser.value(truth_opt);
    auto writeTruth = [&] {
        if (truth_path.isEmpty()) {
            return true;
        }
        QString error;
        if (!saveTruth(*module.scenarioTruth(), truth_path, &error)) {
            std::fprintf(stderr, "beltnav-sim: %s: %s\n", qPrintable(truth_path),
                         qPrintable(error));
            return false;
        }
        return true;
    };
    if (!writeTruth()) {
        return 2;
    }

    Pty pty;
    QString error;
    if (!pty.open(&error)) {
        return fail(error);
    }
    const QString link = parser.value(link_opt);
    if (!link.isEmpty() && !linkTo(pty.slave_path, link, &error)) {
        return fail(error);
    }

    struct sigaction sa {};
    sa.sa_handler = onStopSignal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    std::signal(SIGPIPE, SIG_IGN);

    std::printf("%s\n", pty.slave_path.c_str());
    std::fflush(stdout);
    std::fprintf(stderr, "beltnav-sim: %s, seed %llu, %u Hz, %s errors%s\n", simScenarioName(id),
                 static_cast<unsigned long long>(settings.seed), settings.rate_hz,
                 qPrintable(errors), loop ? ", looping" : "");

    // The bytes a slow reader has not taken yet; beyond a UART-like limit a module's output is
    // dropped frame-whole, as a real module's transmit buffer would overflow.
    TransmitQueue queue(64 * 1024);
    std::uint64_t dropped_while_away = 0;
    std::uint64_t runs_seen = 0;
    std::uint64_t ends_seen = 0;
    bool connected = false;
    const double t0 = monotonic_s();
    std::uint8_t in[512];

    while (g_stop == 0) {
        // In slices of at most 10 ms, each offered on its own: after a stall (the process
        // stopped, a loaded machine) the queue takes the frames that fit and drops the rest,
        // rather than one chunk of the whole stall that fits nowhere.
        const double now_s = monotonic_s() - t0;
        do {
            module.advance(std::min(now_s, module.time_s() + 0.01));
            const std::vector<std::uint8_t>& out = module.output();
            if (connected) {
                queue.offer(out);  // whole frames, or none
            } else {
                dropped_while_away += out.size();
            }
            module.clearOutput();
        } while (module.time_s() < now_s);
        while (!queue.pending().empty()) {
            const ssize_t n = ::write(pty.master, queue.pending().data(), queue.pending().size());
            if (n <= 0) {
                break;  // EAGAIN: the reader is behind; EIO: it went away
            }
            queue.consume(static_cast<std::size_t>(n));
        }

        const VirtualModuleDiagnostics& d = module.diagnostics();
        if (d.scenario_runs > runs_seen) {
            if (runs_seen == 0) {
                writeTruth();  // exact now: time 0 is the stream start
                std::fprintf(stderr, "beltnav-sim: scenario started\n");
            }
            runs_seen = d.scenario_runs;
        }
        if (d.scenarios_ended > ends_seen) {
            ends_seen = d.scenarios_ended;
            std::fprintf(stderr, "beltnav-sim: scenario ended (%llu)\n",
                         static_cast<unsigned long long>(ends_seen));
            if (parser.isSet(exit_opt) && !loop) {
                if (connected) {
                    dropped_while_away += handOver(pty, queue, 2.0);
                }
                break;
            }
        }

        pollfd p{pty.master, POLLIN, 0};
        const int r = poll(&p, 1, 5);
        if (r < 0) {
            continue;  // EINTR: a signal, the loop condition decides
        }
        // POLLHUP: no process has the slave open. Keep running, send nothing (it would sit
        // in the pty as stale data for the next opener), and do not spin.
        const bool hup = (p.revents & POLLHUP) != 0;
        if (hup != !connected) {
            connected = !hup;
            if (!connected) {
                // What the host that left did not read is not the next host's: neither the
                // frames still queued nor those in the pty (with the head of a frame whose
                // tail was queued, which would reach the next host cut).
                dropped_while_away += queue.pending().size() + flushPty(pty.slave_path);
            }
            queue.clear();
            std::fprintf(stderr, "beltnav-sim: host %s\n", connected ? "connected" : "away");
        }
        if ((p.revents & POLLIN) != 0) {
            const ssize_t n = ::read(pty.master, in, sizeof in);
            if (n > 0) {
                module.receive(in, static_cast<std::size_t>(n));
            }
        }
        if (hup) {
            sleep_s(0.005);
        }
    }

    if (!link.isEmpty()) {
        unlinkIfOurs(pty.slave_path, link);
    }
    const VirtualModuleDiagnostics& d = module.diagnostics();
    std::fprintf(stderr,
                 "beltnav-sim: stopped after %.1f s: %llu samples streamed, %llu commands, %llu "
                 "bytes not read because no host was connected or one left, %llu bytes (%llu "
                 "chunks of whole frames) dropped while the host read too slowly\n",
                 d.t_s, static_cast<unsigned long long>(d.samples_sent),
                 static_cast<unsigned long long>(d.commands),
                 static_cast<unsigned long long>(dropped_while_away),
                 static_cast<unsigned long long>(queue.droppedBytes()),
                 static_cast<unsigned long long>(queue.droppedChunks()));
    return 0;
}
