// SerialTransport: QSerialPort in the caller's thread. A loss is seen as ResourceError or
// ReadError (device unplugged, rfcomm dropped, pty master closed: read() fails with EIO), as
// readyRead with nothing to read (EOF), or by the silence watchdog.
#include "beltnav/device/serial_transport.h"

#include <QFileInfo>
#include <algorithm>

#include "beltnav/device/serial_ports.h"

namespace beltnav::device {

namespace {
const QString kChooseAPort = QStringLiteral(
    "choose the module's port, such as /dev/rfcomm0, /dev/ttyUSB0 or /dev/ttyACM0, or the pty "
    "beltnav-sim prints");
const QString kNotASerialPort = QStringLiteral("not a serial port: ") + kChooseAPort;
}  // namespace

QString openFailureHint(QSerialPort::SerialPortError error) {
    switch (error) {
        case QSerialPort::DeviceNotFoundError:
            return QStringLiteral(
                "is the module plugged in? A Bluetooth module is bound "
                "first: rfcomm bind /dev/rfcomm0 ADDRESS");
        case QSerialPort::PermissionError:
            return QStringLiteral(
                "serial ports belong to the dialout group: sudo adduser "
                "$USER dialout, then log in again; or another program has "
                "the port open");
        case QSerialPort::UnsupportedOperationError:  // ENOTTY: a file, /dev/null
            return kNotASerialPort;
        default:
            return {};
    }
}

SerialTransport::SerialTransport(const SerialTransportSettings& settings, QObject* parent)
    : Transport(parent), settings_(settings) {
    retry_timer_.setSingleShot(true);
    silence_timer_.setSingleShot(true);
    connect(&retry_timer_, &QTimer::timeout, this, &SerialTransport::onRetry);
    connect(&silence_timer_, &QTimer::timeout, this, &SerialTransport::onSilence);
    connect(&port_, &QSerialPort::readyRead, this, &SerialTransport::onReadyRead);
    connect(&port_, &QSerialPort::errorOccurred, this, &SerialTransport::onError);
}

SerialTransport::~SerialTransport() {
    retry_timer_.stop();
    silence_timer_.stop();
    if (port_.isOpen())
        port_.close();
}

bool SerialTransport::tryOpen(QString* error) {
    ++diag_.open_attempts;
    if (port_.isOpen())
        port_.close();
    if (QFileInfo(settings_.path).isDir()) {  // QSerialPort says only "Is a directory"
        if (error)
            *error = QStringLiteral("%1: is a directory (%2)").arg(settings_.path, kNotASerialPort);
        return false;
    }
    // Never a module, and opening it would take another program's keystrokes.
    if (const auto user = terminalUser(settings_.path)) {
        if (error)
            *error = QStringLiteral("%1: is the terminal of process %2 (%3), not a module (%4)")
                         .arg(settings_.path)
                         .arg(user->pid)
                         .arg(user->command, kChooseAPort);
        return false;
    }
    port_.setPortName(settings_.path);
    port_.setBaudRate(settings_.baud_rate);
    port_.setDataBits(QSerialPort::Data8);
    port_.setParity(QSerialPort::NoParity);
    port_.setStopBits(QSerialPort::OneStop);
    port_.setFlowControl(QSerialPort::NoFlowControl);
    if (!port_.open(QIODevice::ReadWrite)) {
        if (error) {
            *error = QStringLiteral("%1: %2").arg(settings_.path, port_.errorString());
            if (const QString hint = openFailureHint(port_.error()); !hint.isEmpty())
                *error += QStringLiteral(" (") + hint + QLatin1Char(')');
        }
        return false;
    }
    port_.clearError();
    return true;
}

void SerialTransport::open() {
    retry_timer_.stop();
    resetReconnects();
    got_bytes_ = false;  // a new connection: an idle module is not a lost one
    diag_.current_backoff_ms = 0;
    setState(State::Opening);
    QString error;
    if (!tryOpen(&error)) {
        setLastError(error);
        setState(State::Failed);
        emit errorOccurred(error);
        return;
    }
    setLastError({});
    setState(State::Open);
}

void SerialTransport::close() {
    retry_timer_.stop();
    silence_timer_.stop();
    if (port_.isOpen())
        port_.close();
    setState(State::Closed);
}

bool SerialTransport::write(const QByteArray& bytes) {
    if (state() != State::Open)
        return false;
    const qint64 n = port_.write(bytes);
    if (n != bytes.size()) {
        emit errorOccurred(
            QStringLiteral("%1: write failed: %2").arg(settings_.path, port_.errorString()));
        return false;
    }
    diag_.bytes_written += n;
    return true;
}

void SerialTransport::setStreamingExpected(bool expected) {
    streaming_expected_ = expected;
    if (!expected)
        silence_timer_.stop();
    else if (state() == State::Open && got_bytes_ && settings_.silence_timeout_ms > 0)
        silence_timer_.start(settings_.silence_timeout_ms);
}

void SerialTransport::onReadyRead() {
    if (state() != State::Open)
        return;
    const QByteArray bytes = port_.readAll();
    if (bytes.isEmpty()) {
        // Readable with nothing to read is end of file: the far side of a pty went away.
        if (port_.error() != QSerialPort::NoError || !port_.isOpen())
            return;  // onError handles it
        lose(QStringLiteral("%1: end of file").arg(settings_.path));
        return;
    }
    diag_.bytes_read += bytes.size();
    got_bytes_ = true;
    if (streaming_expected_ && settings_.silence_timeout_ms > 0)
        silence_timer_.start(settings_.silence_timeout_ms);
    emit bytesReceived(bytes);
}

void SerialTransport::onError(QSerialPort::SerialPortError error) {
    if (error == QSerialPort::NoError || state() != State::Open)
        return;
    if (error == QSerialPort::ResourceError || error == QSerialPort::ReadError) {
        ++diag_.losses_on_error;
        // A read that ends (the far side of a pty closed, rfcomm released) comes as ReadError
        // with whatever errno was left from before ("Inappropriate ioctl for device"): it is
        // said as what it is. A resource error (unplugged) has its own reason.
        lose(error == QSerialPort::ResourceError
                 ? QStringLiteral("%1: link lost (resource error: %2)")
                       .arg(settings_.path, port_.errorString())
                 : QStringLiteral("%1: link lost (nothing more to read: the module's side "
                                  "closed the port or the device went away)")
                       .arg(settings_.path));
        return;
    }
    if (error == QSerialPort::TimeoutError)
        return;
    emit errorOccurred(QStringLiteral("%1: %2").arg(settings_.path, port_.errorString()));
    port_.clearError();
}

void SerialTransport::onSilence() {
    if (state() != State::Open || !got_bytes_ || !streaming_expected_)
        return;
    ++diag_.losses_on_silence;
    lose(QStringLiteral("%1: no data for %2 ms")
             .arg(settings_.path)
             .arg(settings_.silence_timeout_ms));
}

void SerialTransport::lose(const QString& reason) {
    silence_timer_.stop();
    // Closing from inside QSerialPort's own signal is allowed; it stops its notifiers.
    if (port_.isOpen())
        port_.close();
    port_.clearError();
    setLastError(reason);
    if (settings_.reconnect) {
        diag_.current_backoff_ms = settings_.reconnect_initial_ms;
        setState(State::Reconnecting);
        retry_timer_.start(diag_.current_backoff_ms);
    } else {
        setState(State::Failed);
    }
    emit linkLost(reason);
}

void SerialTransport::onRetry() {
    if (state() != State::Reconnecting)
        return;
    QString error;
    if (tryOpen(&error)) {
        countReconnect();
        diag_.current_backoff_ms = 0;
        setState(State::Open);
        // The module spoke on this connection before the loss: a reopened port that stays
        // silent is still lost (an rfcomm link can come back without its module).
        if (state() == State::Open && got_bytes_ && streaming_expected_ &&
            settings_.silence_timeout_ms > 0)
            silence_timer_.start(settings_.silence_timeout_ms);
        return;
    }
    setLastError(error);
    diag_.current_backoff_ms =
        std::min(settings_.reconnect_max_ms, std::max(1, diag_.current_backoff_ms) * 2);
    retry_timer_.start(diag_.current_backoff_ms);
}

}  // namespace beltnav::device
