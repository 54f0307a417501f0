// The one interface behind which the serial port, the in-process virtual module and the replay
// of a recording sit. A transport is a byte pipe: it carries protocol frames both ways and
// reports its state; decoding, health counters and recording live in DeviceLink, so the GUI
// never knows which transport it has.
#pragma once

#include <QByteArray>
#include <QObject>
#include <QString>

namespace beltnav::device {

class Transport : public QObject {
    Q_OBJECT
  public:
    enum class State {
        Closed,        ///< not open, by request
        Opening,       ///< open() in progress
        Open,          ///< bytes flow
        Reconnecting,  ///< the link was lost; retrying with backoff
        Failed,        ///< gave up (bad path, permission, end of a replay file...)
    };
    Q_ENUM(State)

    explicit Transport(QObject* parent = nullptr) : QObject(parent) {}
    ~Transport() override = default;

    /// "serial", "virtual" or "replay".
    virtual QString kind() const = 0;
    /// For people: the port path, "Virtual belt module", or the recording's file name.
    virtual QString description() const = 0;
    /// Starts opening; never blocks the caller's thread. Progress arrives as stateChanged().
    virtual void open() = 0;
    /// Closes and stops any reconnection; state becomes Closed.
    virtual void close() = 0;
    /// Queues bytes (host commands) for the module; returns false when not open.
    virtual bool write(const QByteArray& bytes) = 0;
    /// Whether the module is asked to stream (true until said otherwise). A transport that
    /// takes a long silence for a lost link watches only while it is: a module told to stop
    /// streaming is silent by request. The default ignores it.
    virtual void setStreamingExpected(bool expected) { (void)expected; }

    State state() const { return state_; }
    /// How many times the link was re-established after a loss since open().
    int reconnects() const { return reconnects_; }
    /// The last error or loss reason, empty when none.
    QString lastError() const { return last_error_; }

  signals:
    void stateChanged(beltnav::device::Transport::State state);
    /// Raw bytes from the module, in arrival order.
    void bytesReceived(const QByteArray& bytes);
    /// The link dropped (device removed, read error, far side closed); `reason` is for people.
    void linkLost(const QString& reason);
    /// A failure to open or write; `message` is for people.
    void errorOccurred(const QString& message);

  protected:
    void setState(State state) {
        if (state == state_)
            return;
        state_ = state;
        emit stateChanged(state_);
    }
    void countReconnect() { ++reconnects_; }
    void resetReconnects() { reconnects_ = 0; }
    void setLastError(const QString& error) { last_error_ = error; }

  private:
    State state_ = State::Closed;
    int reconnects_ = 0;
    QString last_error_;
};

}  // namespace beltnav::device
