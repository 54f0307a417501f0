// Transport over a serial device: a Bluetooth rfcomm port, a USB-UART, a CDC-ACM port, a pty
// or a symlink to any of them. Non-blocking in the caller's thread; detects link loss and
// reconnects to the same path with exponential backoff.
#pragma once

#include <QSerialPort>
#include <QString>
#include <QTimer>

#include "beltnav/device/transport.h"

namespace beltnav::device {

struct SerialTransportSettings {
    QString path;                    ///< e.g. /dev/rfcomm0, /dev/ttyUSB0, a pty or a symlink
    qint32 baud_rate = 115200;       ///< 8N1, no flow control; rfcomm ignores it
    bool reconnect = true;           ///< retry the same path after a link loss
    int reconnect_initial_ms = 250;  ///< first retry delay after a loss
    int reconnect_max_ms = 4000;     ///< the delay doubles up to this cap
    /// Fallback loss detection: once bytes have flowed since open(), this long without any
    /// is a link loss (a radio link can die without an error), while the module is expected
    /// to stream (Transport::setStreamingExpected); a reconnection is watched from the moment
    /// it opens, so a port that comes back without its module is retried. 0 disables it.
    int silence_timeout_ms = 2000;
};

/// How the transport noticed its losses, for the UI and tests.
struct SerialTransportDiagnostics {
    int losses_on_error = 0;    ///< QSerialPort ResourceError / ReadError
    int losses_on_silence = 0;  ///< the silence watchdog fired
    int open_attempts = 0;
    int current_backoff_ms = 0;
    qint64 bytes_read = 0;
    qint64 bytes_written = 0;
};

/// What the operator can do about a port that would not open, for the error line: a missing
/// port may be an unbound rfcomm device, a refused one a user outside the dialout group or a
/// port another program holds. Empty for the errors with nothing to add.
QString openFailureHint(QSerialPort::SerialPortError error);

class SerialTransport : public Transport {
    Q_OBJECT
  public:
    explicit SerialTransport(const SerialTransportSettings& settings, QObject* parent = nullptr);
    ~SerialTransport() override;

    QString kind() const override { return QStringLiteral("serial"); }
    QString description() const override { return settings_.path; }
    /// Tries to open at once (fails fast, state Failed, on a bad path or permissions).
    void open() override;
    void close() override;
    bool write(const QByteArray& bytes) override;
    /// Pauses the silence watchdog while the module is told not to stream; turned back on,
    /// it waits `silence_timeout_ms` from now for the first bytes.
    void setStreamingExpected(bool expected) override;

    const SerialTransportSettings& settings() const { return settings_; }
    const SerialTransportDiagnostics& diagnostics() const { return diag_; }

  private:
    bool tryOpen(QString* error);
    void onReadyRead();
    void onError(QSerialPort::SerialPortError error);
    void onSilence();
    void lose(const QString& reason);
    void onRetry();

    SerialTransportSettings settings_;
    SerialTransportDiagnostics diag_;
    QSerialPort port_;
    QTimer retry_timer_;
    QTimer silence_timer_;
    bool got_bytes_ = false;  // since open(): reconnections keep it
    bool streaming_expected_ = true;
};

}  // namespace beltnav::device
