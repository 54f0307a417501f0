// DeviceLink: decoding, session time line, health and the command queue over any Transport.
#include "beltnav/device/device_link.h"

#include <algorithm>
#include <cstring>

#include "beltnav/device/recording.h"

namespace beltnav::device {

namespace {

void addCounters(FrameDecoderDiagnostics& into, const FrameDecoderDiagnostics& d) {
    into.bytes_received += d.bytes_received;
    into.frames_ok += d.frames_ok;
    into.crc_errors += d.crc_errors;
    into.bytes_skipped += d.bytes_skipped;
    into.oversize_frames += d.oversize_frames;
    into.unknown_types += d.unknown_types;
    into.version_mismatches += d.version_mismatches;
    into.malformed_payloads += d.malformed_payloads;
}

}  // namespace

DeviceLink::DeviceLink(const DeviceLinkSettings& settings, QObject* parent)
    : QObject(parent),
      settings_(settings),
      decoder_([this](const Frame& f) { onFrame(f); }),
      session_clock_(settings.nominal_period_s) {
    elapsed_.start();
    clock_ = [this] { return elapsed_.nsecsElapsed(); };
    command_timer_.setSingleShot(true);
    connect(&command_timer_, &QTimer::timeout, this, &DeviceLink::onTimeout);
    health_timer_.setInterval(settings_.health_interval_ms);
    connect(&health_timer_, &QTimer::timeout, this, &DeviceLink::onHealthTimer);
    health_timer_.start();
    restart_timer_.setSingleShot(true);
    connect(&restart_timer_, &QTimer::timeout, this, [this] {
        if (!streaming_wanted_ || !transport_ || transport_->state() != Transport::State::Open ||
            sampleCount() != samples_at_reconnect_)
            return;
        ++stream_restarts_;
        getInfo();
        enqueue(StartStreaming{});
    });
    batch_.reserve(256);
}

DeviceLink::~DeviceLink() = default;

void DeviceLink::setClock(std::function<std::int64_t()> now_ns) {
    clock_ = std::move(now_ns);
}

void DeviceLink::setTransport(Transport* transport) {
    if (transport_ != nullptr) {
        disconnect(transport_, nullptr, this, nullptr);
        if (transport != transport_)  // the same one again goes on counting its own
            reconnects_base_ += transport_->reconnects();
        flushDecoderTail();
    }
    // Another transport may reach another module (or none): what the last one said of itself
    // is not shown for it, its commands are not sent to it, and its first samples are not
    // judged by the last one's sequence numbers. The next DeviceInfo names it.
    if (transport != transport_) {
        if (device_info_)
            serial_before_switch_ = device_info_->serial_number;
        device_info_.reset();
        sequence_unverified_ = true;
        // A new connection, not a reconnection of the last one.
        link_was_lost_ = false;
        restart_timer_.stop();
        if (!queue_.empty())
            dropCommands(QStringLiteral("the port changed before the module answered"));
    }
    if (transport != nullptr && transport != transport_) {
        transport_ = nullptr;  // the base holds no transport's state or reconnections
        connection_base_ = health();
        connection_first_sample_ = sampleCount();
        connection_start_ns_ = now();
    }
    transport_ = transport;
    if (transport_ == nullptr)
        return;
    connect(transport_, &Transport::bytesReceived, this, &DeviceLink::onBytes);
    connect(transport_, &Transport::linkLost, this, &DeviceLink::onLinkLost);
    connect(transport_, &Transport::stateChanged, this, &DeviceLink::onState);
    connect(transport_, &QObject::destroyed, this, [this](QObject* gone) {
        if (gone == transport_)
            transport_ = nullptr;
    });
}

void DeviceLink::setRecorder(RecordingWriter* writer) {
    recorder_ = writer;
}

void DeviceLink::flushDecoderTail() {
    // The connection ended: frames held behind a false sync are delivered now, the partial
    // frame it cut off is counted as skipped, and the next connection starts on a clean
    // decoder.
    decoder_.finish();
    deliverBatch();
    FrameDecoderDiagnostics d = decoder_.diagnostics();
    d.bytes_skipped += decoder_.bufferedBytes();
    addCounters(retired_, d);
    decoder_.reset();
}

void DeviceLink::onBytes(const QByteArray& bytes) {
    decode_ns_ = now();
    decoder_.feed(reinterpret_cast<const std::uint8_t*>(bytes.constData()),
                  static_cast<std::size_t>(bytes.size()));
    deliverBatch();
}

void DeviceLink::deliverBatch() {
    if (batch_.empty())
        return;
    samples_.insert(samples_.end(), batch_.begin(), batch_.end());
    const std::size_t cap = std::max<std::size_t>(settings_.max_retained_samples, 1);
    if (samples_.size() > cap) {
        const std::size_t drop = samples_.size() - cap;
        samples_.erase(samples_.begin(), samples_.begin() + static_cast<std::ptrdiff_t>(drop));
        first_index_ += drop;
    }
    emit samplesReceived(batch_);
    batch_.clear();
}

void DeviceLink::onFrame(const Frame& frame) {
    last_frame_ns_ = decode_ns_;
    if (recorder_ != nullptr) {
        const std::uint64_t errors = recorder_->diagnostics().write_errors;
        if (!recorder_->appendFrame(frame.bytes) && recorder_->diagnostics().write_errors > errors)
            failRecording();
    }
    switch (frame.frameType()) {
        case FrameType::Sample:
            if (auto s = parseSample(frame))
                onSample(*s, decode_ns_);
            return;
        case FrameType::DeviceInfo:
            if (auto m = parseMessage(frame)) {
                // The samples decoded before it go first, so that whoever acts on it (another
                // module, another rate) does so where it came in the stream, whatever the
                // size of the chunk it came in.
                deliverBatch();
                device_info_ = std::get<DeviceInfo>(*m);
                if (device_info_->sample_rate_hz > 0)  // a reset is spliced one period on
                    session_clock_.setNominalPeriod(1.0 / device_info_->sample_rate_hz);
                emit deviceInfoReceived(*device_info_);
                answered(static_cast<std::uint8_t>(FrameType::GetInfo), true, {});
            }
            return;
        case FrameType::Ack:
            if (auto m = parseMessage(frame)) {
                const Ack ack = std::get<Ack>(*m);
                emit ackReceived(ack);
                answered(ack.command, ack.ok(),
                         QStringLiteral("refused by the module (%1, status %2)")
                             .arg(QLatin1String(ackStatusText(ack.status)))
                             .arg(static_cast<int>(ack.status)));
            }
            return;
        case FrameType::Pong:
            if (auto m = parseMessage(frame)) {
                const Pong pong = std::get<Pong>(*m);
                double rtt = -1.0;
                if (!queue_.empty() &&
                    queue_.front().type == static_cast<std::uint8_t>(FrameType::Ping) &&
                    queue_.front().ping_token == pong.token) {
                    rtt = static_cast<double>(decode_ns_ - queue_.front().sent_ns) * 1e-9;
                    answered(static_cast<std::uint8_t>(FrameType::Ping), true, {});
                }
                emit pongReceived(pong.token, rtt);
            }
            return;
        case FrameType::SimEvent:
            emit simEventReceived(QByteArray(reinterpret_cast<const char*>(frame.payload.data()),
                                             static_cast<qsizetype>(frame.payload.size())));
            return;
        default:
            return;  // host -> module types echoed back: nothing to do
    }
}

void DeviceLink::onSample(const SampleFrame& s, std::int64_t now_ns) {
    // StartStreaming restarts the sequence but not the device clock, so a pause in streaming
    // stays on the time line as it happened; only a clock that went back is spliced. A sample
    // whose time its sequence number rules out (a damaged frame that passed its CRC) is
    // dropped before it moves the time line; the next one counts it as lost.
    if (sequence_unverified_) {
        sequence_unverified_ = false;
        const bool same_module = device_info_ && device_info_->serial_number != 0 &&
                                 device_info_->serial_number == serial_before_switch_;
        if (!same_module)
            session_clock_.forgetSequence();
    }
    const std::optional<std::uint32_t> before = session_clock_.lastSequence();
    const std::optional<double> placed = session_clock_.place(s.sequence, s.device_time_us);
    if (!placed)
        return;
    if (before) {
        const std::uint32_t step = s.sequence - *before;
        if (step >= 2 && step <= 0x80000000u) {
            ++sequence_gaps_;
            samples_lost_ += step - 1;
            recent_losses_.emplace_back(now_ns, step - 1);
            const auto window_ns = static_cast<std::int64_t>(settings_.recent_loss_window_s * 1e9);
            while (!recent_losses_.empty() && recent_losses_.front().first < now_ns - window_ns)
                recent_losses_.pop_front();
        } else if (step != 1) {
            ++sequence_restarts_;
        }
    }
    const double t_s = *placed;
    LinkSample out;
    out.sequence = s.sequence;
    out.device_time_us = s.device_time_us;
    out.arrival_s = static_cast<double>(now_ns) * 1e-9;
    out.raw.t_s = t_s;
    std::copy(std::begin(s.accel_lsb), std::end(s.accel_lsb), out.raw.accel_lsb);
    std::copy(std::begin(s.gyro_lsb), std::end(s.gyro_lsb), out.raw.gyro_lsb);
    out.raw.temperature_lsb = s.temperature_lsb;
    batch_.push_back(out);
}

void DeviceLink::onLinkLost(const QString& reason) {
    ++link_losses_;
    link_was_lost_ = true;
    restart_timer_.stop();
    flushDecoderTail();
    emit linkLost(reason);
}

void DeviceLink::onState(Transport::State state) {
    if (state == Transport::State::Open && link_was_lost_) {
        link_was_lost_ = false;
        samples_at_reconnect_ = sampleCount();
        if (streaming_wanted_ && settings_.restart_stream_after_ms > 0)
            restart_timer_.start(settings_.restart_stream_after_ms);
    }
    if (state != Transport::State::Open)
        restart_timer_.stop();
    // Disconnect (or a port that failed) reports no link loss, but ends the connection too:
    // what waits behind a false sync is delivered now, not mixed into the next connection.
    if (state == Transport::State::Closed || state == Transport::State::Failed)
        flushDecoderTail();
    if (state == Transport::State::Open && !queue_.empty()) {
        queue_.front().attempts = 0;
        sendHead();
    }
    emit stateChanged(state);
}

std::vector<LinkSample> DeviceLink::samplesSince(std::size_t index) const {
    if (index >= sampleCount())
        return {};
    const std::size_t from = index > first_index_ ? index - first_index_ : 0;
    return std::vector<LinkSample>(samples_.begin() + static_cast<std::ptrdiff_t>(from),
                                   samples_.end());
}

LinkHealth DeviceLink::health() const {
    return measure(0, std::numeric_limits<std::int64_t>::min());
}

LinkHealth DeviceLink::connectionHealth() const {
    LinkHealth h = measure(connection_first_sample_, connection_start_ns_);
    const LinkHealth& b = connection_base_;
    h.bytes_received -= b.bytes_received;
    h.frames_ok -= b.frames_ok;
    h.crc_errors -= b.crc_errors;
    h.bytes_skipped -= b.bytes_skipped;
    h.dropped_frames -= b.dropped_frames;
    h.samples -= b.samples;
    h.samples_lost -= b.samples_lost;
    h.sequence_gaps -= b.sequence_gaps;
    h.sequence_restarts -= b.sequence_restarts;
    h.clock_splices -= b.clock_splices;
    h.implausible_samples -= b.implausible_samples;
    h.link_losses -= b.link_losses;
    h.reconnects -= b.reconnects;
    h.commands_failed -= b.commands_failed;
    h.stream_restarts -= b.stream_restarts;
    return h;
}

LinkHealth DeviceLink::measure(std::size_t first_sample, std::int64_t from_ns) const {
    LinkHealth h;
    FrameDecoderDiagnostics d = retired_;
    addCounters(d, decoder_.diagnostics());
    h.state = transport_ ? transport_->state() : Transport::State::Closed;
    h.bytes_received = d.bytes_received;
    h.frames_ok = d.frames_ok;
    h.crc_errors = d.crc_errors;
    h.bytes_skipped = d.bytes_skipped;
    h.dropped_frames = d.unknown_types + d.version_mismatches + d.malformed_payloads;
    h.samples = sampleCount();
    h.samples_lost = samples_lost_;
    h.sequence_gaps = sequence_gaps_;
    h.sequence_restarts = sequence_restarts_;
    h.clock_splices = session_clock_.splices();
    h.implausible_samples = session_clock_.implausible();
    h.stream_restarts = stream_restarts_;
    h.link_losses = link_losses_;
    h.reconnects = reconnects_base_ + (transport_ ? transport_->reconnects() : 0);
    h.commands_pending = static_cast<int>(queue_.size());
    h.commands_failed = commands_failed_;
    const std::int64_t t_ns = now();
    if (last_frame_ns_ >= 0 && last_frame_ns_ >= from_ns)
        h.last_frame_age_s = static_cast<double>(t_ns - last_frame_ns_) * 1e-9;
    // The retained samples numbered first_sample on: the newest `counted` of samples_.
    const std::size_t counted =
        sampleCount() > first_sample ? std::min(samples_.size(), sampleCount() - first_sample) : 0;
    const auto newest = samples_.rbegin();
    const auto past_oldest = newest + static_cast<std::ptrdiff_t>(counted);
    const double window = settings_.rate_window_s;
    const double t_now = static_cast<double>(t_ns) * 1e-9;
    std::size_t arrived = 0;
    for (auto it = newest; it != past_oldest && it->arrival_s > t_now - window; ++it)
        ++arrived;
    // A link opened less than a window ago is measured over the time it has had: over the
    // whole window it read 59 Hz for a 100 Hz module half a second after connecting.
    double span = window;
    if (arrived > 0 && arrived == counted)
        span = std::clamp(t_now - (past_oldest - 1)->arrival_s, 0.2, window);
    h.rate_arrival_hz = static_cast<double>(arrived) / span;
    const auto loss_window_ns = static_cast<std::int64_t>(settings_.recent_loss_window_s * 1e9);
    for (const auto& [at_ns, n] : recent_losses_)
        if (at_ns >= t_ns - loss_window_ns && at_ns >= from_ns)
            h.samples_lost_recent += n;
    if (device_info_)
        h.nominal_rate_hz = device_info_->sample_rate_hz;
    if (counted >= 2) {
        const double t_last = newest->raw.t_s;
        std::size_t n = 0;
        double t_first = t_last;
        for (auto it = newest; it != past_oldest && it->raw.t_s > t_last - window; ++it) {
            ++n;
            t_first = it->raw.t_s;
        }
        if (n >= 2 && t_last > t_first)
            h.rate_device_hz = static_cast<double>(n - 1) / (t_last - t_first);
    }
    return h;
}

void DeviceLink::onHealthTimer() {
    if (recorder_ != nullptr && recorder_->isOpen() && !recorder_->flush())
        failRecording();
    emit healthUpdated(health());
}

void DeviceLink::failRecording() {
    // Nothing more is appended: after a short write the file would hold a frame cut in two
    // in its middle. What it holds so far stays readable.
    const QString why = recorder_->lastError();
    recorder_ = nullptr;
    emit recordingFailed(why);
}

// ---------------------------------------------------------------------------------------------

void DeviceLink::startStreaming() {
    streaming_wanted_ = true;
    if (transport_)
        transport_->setStreamingExpected(true);
    enqueue(StartStreaming{});
}
void DeviceLink::stopStreaming() {
    streaming_wanted_ = false;
    restart_timer_.stop();
    // Silent by request from now on: a transport that watches for silence must not take it
    // for a lost link.
    if (transport_)
        transport_->setStreamingExpected(false);
    enqueue(StopStreaming{});
}
void DeviceLink::setRate(std::uint16_t rate_hz) {
    enqueue(SetRate{rate_hz});
    // Then the module's own word on its rate (taken or not): nominal_rate_hz and the time
    // line's splice step follow its DeviceInfo, and a stale 100 Hz would call 50 Hz degraded.
    enqueue(GetInfo{});
}
void DeviceLink::getInfo() {
    enqueue(GetInfo{});
}

std::uint32_t DeviceLink::ping() {
    const std::uint32_t token = next_token_++;
    enqueue(Ping{token}, token);
    return token;
}

bool DeviceLink::storeCalibration(const QByteArray& blob) {
    const std::span<const std::uint8_t> bytes(
        reinterpret_cast<const std::uint8_t*>(blob.constData()),
        static_cast<std::size_t>(blob.size()));
    const std::vector<StoreCalibrationChunk> chunks = splitCalibrationBlob(bytes);
    if (chunks.empty())
        return false;
    for (std::size_t i = 0; i < chunks.size(); ++i) {
        Pending p;
        p.type = static_cast<std::uint8_t>(FrameType::StoreCalibration);
        encoder_.append(chunks[i], p.frame);  // the chunk's view is copied into the frame here
        p.calibration_chunk = true;
        p.last_chunk = i + 1 == chunks.size();
        p.chunk_offset = chunks[i].offset;
        p.chunk_end = chunks[i].offset + static_cast<int>(chunks[i].data.size());
        queue_.push_back(std::move(p));
    }
    if (queue_.size() == chunks.size())
        sendHead();
    return true;
}

bool DeviceLink::sendFrame(const Message& message) {
    if (transport_ == nullptr)
        return false;
    const std::vector<std::uint8_t> f = encoder_.frame(message);
    if (f.empty())
        return false;
    return transport_->write(
        QByteArray(reinterpret_cast<const char*>(f.data()), static_cast<qsizetype>(f.size())));
}

void DeviceLink::enqueue(const Message& message, std::uint32_t token) {
    Pending p;
    p.type = static_cast<std::uint8_t>(frameTypeOf(message));
    p.ping_token = token;
    if (encoder_.append(message, p.frame) == 0) {
        emit commandFailed(p.type, QStringLiteral("invalid command payload"));
        return;
    }
    queue_.push_back(std::move(p));
    if (queue_.size() == 1)
        sendHead();
}

void DeviceLink::sendHead() {
    if (queue_.empty())
        return;
    Pending& p = queue_.front();
    ++p.attempts;
    p.sent_ns = now();
    // With the link down the attempt counts all the same, so a command fails after its
    // retries instead of waiting for a reconnect that may never come; a link back within
    // them resends it with its attempts renewed (onState).
    if (transport_ != nullptr && transport_->state() == Transport::State::Open)
        transport_->write(QByteArray(reinterpret_cast<const char*>(p.frame.data()),
                                     static_cast<qsizetype>(p.frame.size())));
    command_timer_.start(settings_.command_timeout_ms);
}

void DeviceLink::onTimeout() {
    if (queue_.empty())
        return;
    Pending& p = queue_.front();
    if (p.attempts <= settings_.command_retries) {
        sendHead();
        return;
    }
    const bool down = transport_ == nullptr || transport_->state() != Transport::State::Open;
    answered(p.type, false,
             down ? QStringLiteral("no answer after %1 attempts: the link is down").arg(p.attempts)
                  : QStringLiteral("no answer after %1 attempts").arg(p.attempts));
}

void DeviceLink::dropCommands(const QString& why) {
    command_timer_.stop();
    std::deque<Pending> dropped;
    dropped.swap(queue_);
    bool blob_told = false;
    for (const Pending& p : dropped) {
        if (p.calibration_chunk) {
            // One message for each blob, not for each of its chunks.
            if (p.chunk_offset == 0)
                blob_told = false;
            if (!blob_told) {
                blob_told = true;
                emit calibrationStored(false,
                                       QStringLiteral("calibration not stored: %1").arg(why));
            }
            continue;
        }
        if (p.type == static_cast<std::uint8_t>(FrameType::Ping))
            continue;  // a round-trip probe (or the barrier after a retry): nothing was asked
        emit commandFailed(p.type, why);
    }
}

void DeviceLink::answered(std::uint8_t command, bool ok, const QString& why) {
    if (queue_.empty() || queue_.front().type != command)
        return;  // an unsolicited answer (DeviceInfo at power-up, a late duplicate)
    command_timer_.stop();
    const Pending done = std::move(queue_.front());
    queue_.pop_front();
    // The queue is settled before any signal goes out, as a slot may queue more commands.
    if (done.calibration_chunk && !ok) {
        // Drop the rest of this blob: the module expects offset 0 again.
        while (!queue_.empty() && queue_.front().calibration_chunk)
            queue_.pop_front();
    }
    // A command sent more than once may be answered more than once, and every answer to a type
    // looks alike (an Ack names the command type only). Before the next command of that type,
    // a Ping: the module answers in order, so a late duplicate arrives before its Pong and is
    // dropped as unsolicited instead of being credited to the next command (the next chunk of
    // a calibration, over a Bluetooth link slower than the timeout).
    if (done.attempts > 1 && !queue_.empty() && queue_.front().type == done.type) {
        Pending barrier;
        barrier.type = static_cast<std::uint8_t>(FrameType::Ping);
        barrier.ping_token = next_token_++;
        encoder_.append(Ping{barrier.ping_token}, barrier.frame);
        queue_.push_front(std::move(barrier));
    }
    if (!ok) {
        if (why.startsWith(QStringLiteral("no answer")))
            ++commands_failed_;
        emit commandFailed(command, why);
    }
    if (done.calibration_chunk) {
        const int total = wire::getU16(done.frame.data() + kHeaderBytes);
        if (!ok) {
            emit calibrationStored(false, QStringLiteral("calibration bytes %1-%2 of %3 failed: %4")
                                              .arg(done.chunk_offset)
                                              .arg(done.chunk_end - 1)
                                              .arg(total)
                                              .arg(why));
        } else {
            emit calibrationProgress(done.chunk_end, total);
            if (done.last_chunk)
                emit calibrationStored(true, QStringLiteral("%1 bytes stored").arg(total));
        }
    }
    // A slot may already have sent the new head (enqueue() sends into an empty queue).
    if (!queue_.empty() && queue_.front().attempts == 0)
        sendHead();
}

namespace {

/// What is wrong with a link, the first that applies in this order.
enum class LinkProblem { kNone, kDown, kLosing, kSilent, kSlow };

LinkProblem linkProblem(const LinkHealth& h, const LinkQualitySettings& settings) {
    if (h.state != Transport::State::Open)
        return LinkProblem::kDown;
    if (h.samples_lost_recent > 0)
        return LinkProblem::kLosing;
    if (h.last_frame_age_s > settings.max_frame_age_s)
        return LinkProblem::kSilent;
    if (h.nominal_rate_hz > 0.0 &&
        h.rate_arrival_hz < settings.min_rate_fraction * h.nominal_rate_hz)
        return LinkProblem::kSlow;
    return LinkProblem::kNone;
}

QString problemText(LinkProblem problem, const LinkHealth& h) {
    switch (problem) {
        case LinkProblem::kDown:
            return h.state == Transport::State::Reconnecting ? QObject::tr("reconnecting")
                                                             : QObject::tr("not connected");
        case LinkProblem::kLosing:
            return QObject::tr("%1 lost in the last 10 s").arg(h.samples_lost_recent);
        case LinkProblem::kSilent:
            return QObject::tr("no frame for %1 s").arg(h.last_frame_age_s, 0, 'f', 1);
        case LinkProblem::kSlow:
            return QObject::tr("%1 of %2 Hz")
                .arg(h.rate_arrival_hz, 0, 'f', 0)
                .arg(h.nominal_rate_hz, 0, 'f', 0);
        case LinkProblem::kNone:
            break;
    }
    return {};
}

LinkQuality qualityOf(LinkProblem problem) {
    return problem == LinkProblem::kNone   ? LinkQuality::kGood
           : problem == LinkProblem::kDown ? LinkQuality::kDown
                                           : LinkQuality::kDegraded;
}

}  // namespace

LinkQuality assessLink(const LinkHealth& h, QString* why, const LinkQualitySettings& settings) {
    const LinkProblem problem = linkProblem(h, settings);
    if (why)
        *why = problemText(problem, h);
    return qualityOf(problem);
}

QString linkSummary(const LinkHealth& h, LinkQuality* quality,
                    const LinkQualitySettings& settings) {
    const LinkProblem problem = linkProblem(h, settings);
    if (quality)
        *quality = qualityOf(problem);
    if (problem == LinkProblem::kDown)
        return problemText(problem, h);
    // A slow link says its rate once, against the module's: "48 of 100 Hz · lost 0".
    QString text = problem == LinkProblem::kSlow
                       ? problemText(problem, h)
                       : QObject::tr("%1 Hz").arg(h.rate_arrival_hz, 0, 'f', 0);
    text += QObject::tr(" · lost %1").arg(h.samples_lost);
    if (problem == LinkProblem::kLosing)
        text += QObject::tr(" (%1 in the last 10 s)").arg(h.samples_lost_recent);
    else if (problem == LinkProblem::kSilent)
        text += QStringLiteral(" · ") + problemText(problem, h);
    return text;
}

}  // namespace beltnav::device
