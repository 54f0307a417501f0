// WalkSession: countdown by sample time, recording through the link's recorder hook.
#include "beltnav/device/walk_session.h"

#include <algorithm>
#include <cmath>

#include "beltnav/core/metrics.h"
#include "beltnav/device/device_link.h"
#include "beltnav/device/live_processor.h"

namespace beltnav::device {

const char* toString(WalkState state) {
    switch (state) {
        case WalkState::kIdle:
            return "idle";
        case WalkState::kCountdown:
            return "countdown";
        case WalkState::kWalking:
            return "walking";
        case WalkState::kStopped:
            return "stopped";
    }
    return "?";
}

WalkSession::WalkSession(LiveProcessor* processor, const WalkSessionSettings& settings,
                         QObject* parent)
    : QObject(parent), processor_(processor), settings_(settings), finish_timer_(new QTimer(this)) {
    connect(processor_, &LiveProcessor::processed, this, &WalkSession::onProcessed);
    // The walk's intake is over: so is its recording.
    connect(processor_, &LiveProcessor::walkEnded, this, &WalkSession::stopRecording);
    connect(processor_, &LiveProcessor::moduleChanged, this, &WalkSession::onModuleChanged);
    finish_timer_->setSingleShot(true);
    connect(finish_timer_, &QTimer::timeout, this, [this] {
        if (processor_->finishing())
            processor_->hold();
    });
}

WalkSession::~WalkSession() {
    stopRecording();
}

void WalkSession::start() {
    finish_timer_->stop();
    stopRecording();
    processor_->reset();
    stand_from_s_ = 0.0;
    gaps_seen_ = 0;
    gap_s_seen_ = 0.0;
    stand_check_ = StandCheck{};
    setState(WalkState::kCountdown);
}

void WalkSession::stop() {
    if (!running()) {
        stopRecording();
        return;
    }
    processor_->finishWalk();  // walkEnded, now or once the last step is complete
    if (processor_->finishing())
        finish_timer_->start(std::max(0, settings_.finish_timeout_ms));
    setState(WalkState::kStopped);
}

void WalkSession::endNow() {
    finish_timer_->stop();
    if (running() || processor_->finishing()) {
        processor_->hold();  // walkEnded: the recording closes
        setState(WalkState::kStopped);
    }
    stopRecording();
}

void WalkSession::onModuleChanged(std::uint32_t from_serial, std::uint32_t to_serial) {
    if (running() || processor_->finishing()) {
        finish_timer_->stop();
        const bool was_recording = recording();
        processor_->hold();  // walkEnded: the recording closes
        setState(WalkState::kStopped);
        emit walkEndedByModuleChange(from_serial, to_serial, was_recording);
    } else if (!processor_->held()) {
        processor_->reset();  // no walk to keep: the new unit's mounting is found afresh
    }
}

double WalkSession::elapsed_s() const {
    return processor_->diagnostics().elapsed_s;
}

double WalkSession::countdown_s() const {
    if (state_ != WalkState::kCountdown)
        return 0.0;
    return std::max(0.0, settings_.stand_s - (elapsed_s() - stand_from_s_));
}

void WalkSession::onProcessed() {
    if (state_ != WalkState::kCountdown)
        return;
    const LiveProcessorDiagnostics d = processor_->diagnostics();
    if (d.time_gaps > gaps_seen_) {
        // A hole in the stand: what was stood before it is gone with the filters' state.
        const double gap_s = d.time_gap_s - gap_s_seen_;
        gaps_seen_ = d.time_gaps;
        gap_s_seen_ = d.time_gap_s;
        stand_from_s_ = d.elapsed_s;
        emit standRestarted(gap_s);
    }
    if (d.elapsed_s - stand_from_s_ >= settings_.stand_s) {
        const core::HeadingDiagnostics h = processor_->pipeline().diagnostics().heading;
        stand_check_.judged = true;
        stand_check_.bias_measured = h.bias_valid;
        stand_check_.bias_dps = h.bias_valid ? h.bias_radps.norm() * core::kRadToDeg : 0.0;
        stand_check_.bias_large = stand_check_.bias_dps > settings_.max_stand_bias_dps;
        setState(WalkState::kWalking);
    }
}

void WalkSession::setState(WalkState state) {
    if (state == state_)
        return;
    state_ = state;
    emit stateChanged(state_);
}

bool WalkSession::startRecording(DeviceLink* link, const QString& path,
                                 const RecordingHeader& header, QString* error) {
    stopRecording();
    auto writer = std::make_unique<RecordingWriter>();
    if (!writer->open(path, header, error))
        return false;
    writer_ = std::move(writer);
    recorded_link_ = link;
    recording_path_ = path;
    recorded_link_->setRecorder(writer_.get());
    recording_failed_ =
        connect(link, &DeviceLink::recordingFailed, this, [this](const QString& why) {
            const QString failed = recording_path_;
            stopRecording();
            emit recordingFailed(failed, why);
        });
    return true;
}

void WalkSession::stopRecording() {
    disconnect(recording_failed_);
    if (recorded_link_)
        recorded_link_->setRecorder(nullptr);
    recorded_link_ = nullptr;
    if (writer_)
        writer_->close();
    writer_.reset();
}

Eigen::Vector2d truthPositionAt(const Truth& truth, double t_s) {
    const auto& tr = truth.trajectory;
    if (tr.empty())
        return Eigen::Vector2d(core::kNaN, core::kNaN);
    if (t_s <= tr.front().t_s)
        return tr.front().position_m.head<2>();
    const auto it = std::lower_bound(tr.begin(), tr.end(), t_s,
                                     [](const TruePose& p, double t) { return p.t_s < t; });
    if (it == tr.end())
        return tr.back().position_m.head<2>();
    const TruePose& b = *it;
    const TruePose& a = *(it - 1);
    const double u = (t_s - a.t_s) / (b.t_s - a.t_s);
    return ((1.0 - u) * a.position_m + u * b.position_m).head<2>();
}

double rmsPositionError_m(const LiveProcessor& processor, const Truth& truth,
                          double truth_offset_s) {
    if (truth.trajectory.empty())
        return core::kNaN;
    std::vector<Eigen::Vector2d> est, ref;
    const auto& steps = processor.steps();
    for (auto s = steps.beginSeq(); s < steps.endSeq(); ++s) {
        const core::PdrStep& step = steps.at(s).step;
        est.emplace_back(step.x_m, step.y_m);
        ref.push_back(truthPositionAt(truth, step.event.t_s + truth_offset_s));
    }
    return core::rmsPairedError_m(est, ref);
}

bool recordScenario(const Scenario& scenario, const QString& path, Truth* truth, QString* error,
                    const RecordingHeader& header) {
    RecordingHeader h = header;
    if (h.software.isEmpty())
        h.software = QStringLiteral("beltnav simulator");
    if (h.sample_rate_hz <= 0.0)
        h.sample_rate_hz = scenario.rate_hz;
    RecordingWriterSettings ws;
    ws.sync_to_disk = false;
    RecordingWriter writer(ws);
    if (!writer.open(path, h, error))
        return false;
    ScenarioSimulator sim(scenario);
    DeviceInfo info;
    info.sample_rate_hz = static_cast<std::uint16_t>(std::lround(scenario.rate_hz));
    info.flags = DeviceInfo::kFlagStreaming;
    writer.appendMessage(info);
    core::RawSample raw;
    std::uint32_t sequence = 0;
    while (sim.next(raw)) {
        SampleFrame f;
        f.sequence = sequence++;
        f.device_time_us = static_cast<std::uint64_t>(std::llround(std::max(0.0, raw.t_s) * 1e6));
        std::copy(std::begin(raw.accel_lsb), std::end(raw.accel_lsb), f.accel_lsb);
        std::copy(std::begin(raw.gyro_lsb), std::end(raw.gyro_lsb), f.gyro_lsb);
        f.temperature_lsb = raw.temperature_lsb;
        if (!writer.appendMessage(f)) {
            if (error)
                *error = writer.lastError();
            return false;
        }
    }
    writer.close();
    if (truth)
        *truth = sim.truth();
    return true;
}

}  // namespace beltnav::device
