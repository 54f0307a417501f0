// LiveProcessor: calibrate, run the pipeline, keep what the views draw in bounded rings.
#include "beltnav/device/live_processor.h"

#include <QJsonDocument>
#include <algorithm>
#include <cmath>

#include "beltnav/device/calibration_file.h"
#include "beltnav/device/replay_transport.h"

namespace beltnav::device {

namespace {
std::size_t sampleCapacity(const LiveProcessorSettings& s) {
    return static_cast<std::size_t>(std::ceil(std::max(1.0, s.history_s * s.max_rate_hz)));
}
}  // namespace

LiveProcessor::LiveProcessor(const LiveProcessorSettings& settings, QObject* parent)
    : QObject(parent),
      settings_(settings),
      pipeline_(std::make_unique<core::Pipeline>(settings.pipeline)),
      samples_(sampleCapacity(settings)),
      steps_(std::max<std::size_t>(1, settings.max_steps)),
      envelope_(std::max<std::size_t>(1, settings.max_envelope_bins)) {}

LiveProcessor::~LiveProcessor() {
    if (replay_link_)
        replay_link_->setTransport(nullptr);
}

void LiveProcessor::setSettings(const LiveProcessorSettings& settings) {
    settings_ = settings;
    samples_ = RingBuffer<LiveSample>(sampleCapacity(settings_));
    steps_ = RingBuffer<LiveStep>(std::max<std::size_t>(1, settings_.max_steps));
    envelope_ = RingBuffer<A3dEnvelopeBin>(std::max<std::size_t>(1, settings_.max_envelope_bins));
    reset();
}

void LiveProcessor::setCalibrationFile(const CalibrationFile& file) {
    if (live_calibration_)
        live_calibration_ = file;  // the replay keeps its own until it ends
    else
        calibration_ = file;
}

void LiveProcessor::setCalibration(const core::Calibration& calibration) {
    CalibrationFile file;
    file.calibration = calibration;
    setCalibrationFile(file);
}

void LiveProcessor::setStart(double x0_m, double y0_m, double heading_rad) {
    settings_.pipeline.dead_reckoner.x0_m = x0_m;
    settings_.pipeline.dead_reckoner.y0_m = y0_m;
    settings_.pipeline.heading.initial_heading_rad = heading_rad;
}

void LiveProcessor::setStepLength(const core::StepLengthSettings& step_length) {
    settings_.pipeline.step_length = step_length;
}

double LiveProcessor::sampleRate_hz() const {
    // The module's last word on its rate: the live link's DeviceInfo, or during a replay the
    // last one in the recording (a rate change recorded where it came); until one, the
    // recording's header.
    double rate_hz = 0.0;
    if (link_ && link_->deviceInfo())
        rate_hz = link_->deviceInfo()->sample_rate_hz;
    if (!(rate_hz > 0.0) && replay_)
        rate_hz = replay_->sampleRate_hz();  // the header's, or measured where it has none
    if (std::isfinite(rate_hz) && rate_hz > 0.0)
        return rate_hz;
    return settings_.pipeline.step_detector.sample_rate_hz;
}

void LiveProcessor::reset() {
    core::PipelineSettings pipeline = settings_.pipeline;
    pipeline.step_detector.sample_rate_hz = sampleRate_hz();
    pipeline_ = std::make_unique<core::Pipeline>(pipeline);
    samples_.clear();
    steps_.clear();
    envelope_.clear();
    open_bin_ = {};
    open_index_ = -1;
    processed_ = 0;
    first_t_s_ = core::kNaN;
    last_t_s_ = core::kNaN;
    intake_ = Intake::kOpen;
    finish_at_t_s_ = core::kNaN;
    held_samples_ = 0;
    module_serial_ = link_ && link_->deviceInfo() ? link_->deviceInfo()->serial_number : 0;
    emit resetDone();
}

void LiveProcessor::finishWalk() {
    if (intake_ != Intake::kOpen)
        return;
    intake_ = Intake::kFinishing;
    finish_at_t_s_ = last_t_s_;
    const double open_since_s = pipeline_->stepDetector().diagnostics().step_start_t_s;
    if (processed_ == 0 || !pipeline_->mountingKnown() || std::isnan(open_since_s))
        endIntake();
}

void LiveProcessor::hold() {
    if (intake_ != Intake::kHeld)
        endIntake();
}

void LiveProcessor::endIntake() {
    intake_ = Intake::kHeld;
    emit walkEnded();
}

void LiveProcessor::connectLink(DeviceLink* link) {
    if (link_connection_)
        disconnect(link_connection_);
    if (info_connection_)
        disconnect(info_connection_);
    link_ = link;
    module_serial_ = link_ && link_->deviceInfo() ? link_->deviceInfo()->serial_number : 0;
    if (!link_)
        return;
    link_connection_ =
        connect(link_, &DeviceLink::samplesReceived, this, &LiveProcessor::processBatch);
    info_connection_ =
        connect(link_, &DeviceLink::deviceInfoReceived, this, [this](const DeviceInfo& info) {
            // A module at another rate than the pipeline counts with: the pipeline takes the
            // rate and goes on, so no sample or step of the walk is lost.
            if (const double rate_hz = sampleRate_hz();
                rate_hz != pipeline_->settings().step_detector.sample_rate_hz)
                pipeline_->setSampleRate(rate_hz);
            // Samples before the first DeviceInfo are taken to be the module it names.
            if (info.serial_number == 0 || info.serial_number == module_serial_)
                return;
            const std::uint32_t before = module_serial_;
            module_serial_ = info.serial_number;
            if (before != 0 && processed_ > 0)
                emit moduleChanged(before, info.serial_number);
        });
}

void LiveProcessor::attach(DeviceLink* link) {
    if (replay_)
        endReplay();
    live_link_before_replay_ = nullptr;
    connectLink(link);
}

void LiveProcessor::processBatch(const std::vector<LinkSample>& batch) {
    const std::uint64_t steps_before = steps_.endSeq();
    for (const LinkSample& s : batch)
        processRaw(s.raw, s.arrival_s);
    const auto new_steps = static_cast<int>(steps_.endSeq() - steps_before);
    if (new_steps > 0)
        emit stepsDetected(new_steps);
    emit processed();
}

void LiveProcessor::processRaw(const core::RawSample& raw, double arrival_s) {
    if (intake_ == Intake::kHeld) {
        ++held_samples_;
        return;
    }
    const core::ImuSample sample = calibration_.calibration.apply(raw);
    const int completed = pipeline_->update(sample);

    const core::Pipeline& p = *pipeline_;
    LiveSample out;
    out.t_s = sample.t_s;
    out.arrival_s = arrival_s;
    out.raw_a3d_mps2 = sample.accel_mps2.norm();
    const core::StepDetectorDiagnostics& sd = p.stepDetector().diagnostics();
    if (p.mountingKnown()) {
        out.filtered_a3d_mps2 = sd.filtered_a3d_mps2;
        out.zero_level_mps2 = sd.zero_level_mps2;
        out.max_threshold_mps2 = sd.max_threshold_mps2;
        out.min_threshold_mps2 = sd.min_threshold_mps2;
    }
    const core::HeadingDiagnostics& hd = p.heading().diagnostics();
    out.rate3d_radps = hd.rate3d_radps;
    out.stationary = hd.stationary;
    out.heading_rad = p.pose().heading_rad;
    out.heading_unwrapped_rad = p.heading().unwrappedHeading_rad();
    samples_.push(out);

    for (const core::PdrStep& step : p.newSteps())
        steps_.push(LiveStep{step, sd.zero_level_mps2});
    (void)completed;

    if (processed_ == 0)
        first_t_s_ = sample.t_s;
    const double a = out.filtered_a3d_mps2;
    if (std::isfinite(a) && settings_.envelope_bin_s > 0.0) {
        // A sample out of time order (the pipeline skips it) joins the stretch being filled.
        const auto index = std::max<std::int64_t>(
            0, static_cast<std::int64_t>(
                   std::floor((sample.t_s - first_t_s_) / settings_.envelope_bin_s)));
        if (index > open_index_) {
            if (open_index_ >= 0)
                envelope_.push(open_bin_);
            open_index_ = index;
            open_bin_ = {first_t_s_ + static_cast<double>(index) * settings_.envelope_bin_s, a, a};
        } else {
            open_bin_.min_mps2 = std::min(open_bin_.min_mps2, a);
            open_bin_.max_mps2 = std::max(open_bin_.max_mps2, a);
        }
    }
    last_t_s_ = sample.t_s;
    ++processed_;

    if (intake_ == Intake::kFinishing) {
        // The step open at finishWalk() has been emitted (or dropped by a period rule), or
        // the step now open began after it: nothing more of the walk is to come.
        const core::StepDetectorSettings& limits = p.stepDetector().settings();
        const double open_since_s = sd.step_start_t_s;
        if (std::isnan(open_since_s) || open_since_s > finish_at_t_s_ ||
            sample.t_s - finish_at_t_s_ > limits.max_step_period_s + limits.end_of_walk_timeout_s)
            endIntake();
    }
}

std::vector<A3dEnvelopeBin> LiveProcessor::envelope() const {
    std::vector<A3dEnvelopeBin> bins;
    bins.reserve(envelope_.size() + 1);
    for (auto s = envelope_.beginSeq(); s < envelope_.endSeq(); ++s)
        bins.push_back(envelope_.at(s));
    if (open_index_ >= 0)
        bins.push_back(open_bin_);
    return bins;
}

LiveProcessorDiagnostics LiveProcessor::diagnostics() const {
    LiveProcessorDiagnostics d;
    const core::Pipeline& p = *pipeline_;
    d.samples = processed_;
    d.steps = static_cast<std::uint64_t>(p.steps().size());
    d.first_t_s = first_t_s_;
    d.last_t_s = last_t_s_;
    d.elapsed_s = processed_ > 0 ? last_t_s_ - first_t_s_ : 0.0;
    d.sample_rate_hz = p.settings().step_detector.sample_rate_hz;
    d.moving_average_samples = p.settings().step_detector.movingAverageSamples();
    d.distance_m = p.deadReckoner().diagnostics().distance_m;
    if (!p.steps().empty())
        d.last_step_length_m = p.steps().back().length_m;
    // Cadence over the last few steps of the current walk (a long pause starts a new one).
    const auto& all = p.steps();
    const std::size_t n = all.size();
    const auto want = static_cast<std::size_t>(std::max(1, settings_.cadence_steps));
    if (n >= 2) {
        std::size_t first = n - 1;
        while (first > 0 && n - 1 - first < want && std::isfinite(all[first].period_s))
            --first;
        const double span_s = all[n - 1].event.t_s - all[first].event.t_s;
        const auto periods = static_cast<double>(n - 1 - first);
        if (span_s > 0.0 && periods > 0.0)
            d.cadence_spm = 60.0 * periods / span_s;
    }
    d.heading_rad = p.pose().heading_rad;
    // From the start this walk began with (a start set since is the next walk's).
    d.turned_rad = p.heading().unwrappedHeading_rad() - p.heading().settings().initial_heading_rad;
    d.x_m = p.pose().x_m;
    d.y_m = p.pose().y_m;
    const core::PipelineDiagnostics pd = p.diagnostics();
    d.time_gaps = pd.time_gaps;
    d.time_gap_s = pd.time_gap_s;
    d.longest_gap_s = pd.longest_gap_s;
    d.gap_threshold_s = settings_.pipeline.attitude.max_dt_s;
    d.mounting_known = p.mountingKnown();
    d.stationary = p.heading().stationary();
    d.buffered_samples = samples_.size();
    d.sample_capacity = samples_.capacity();
    d.replaying = replay_ != nullptr;
    if (replay_) {
        d.replay_position_s = replay_->position_s();
        d.replay_duration_s = replay_->duration_s();
    }
    d.held = held();
    d.held_samples = held_samples_;
    return d;
}

std::unique_ptr<ReplayTransport> LiveProcessor::openReplay(const QString& path, double speed,
                                                           QString* error) {
    ReplaySettings rs;
    rs.path = path;
    rs.speed = speed;
    auto replay = std::make_unique<ReplayTransport>(rs);
    // ReplayTransport reads the file at open(); a bad file ends in Failed at once.
    replay->pause();
    replay->open();
    if (replay->state() == Transport::State::Failed || !replay->hasFrames()) {
        if (error)
            *error = replay->lastError().isEmpty() ? tr("%1 holds no frames").arg(path)
                                                   : replay->lastError();
        return nullptr;
    }
    return replay;
}

bool LiveProcessor::startReplay(const QString& path, double speed, QString* error,
                                const std::optional<CalibrationFile>& fallback) {
    auto replay = openReplay(path, speed, error);
    if (!replay)
        return false;
    startReplay(std::move(replay), fallback);
    return true;
}

void LiveProcessor::startReplay(std::unique_ptr<ReplayTransport> replay,
                                const std::optional<CalibrationFile>& fallback) {
    // Only now, with the new file read, does a running replay end.
    if (replay_)
        endReplay();
    std::optional<CalibrationFile> own = fallback;
    CalibrationSource source = CalibrationSource::kFallback;
    const QJsonObject stored = replay->header().calibration;
    if (!stored.isEmpty()) {
        QString ignored;
        if (auto file = parseCalibrationFile(QJsonDocument(stored).toJson(), &ignored);
            file && file->calibration.validate().empty()) {
            own = *file;
            source = CalibrationSource::kRecording;
        }
    }
    if (own) {
        live_calibration_ = calibration_;
        calibration_ = *own;
        calibration_source_ = source;
    }

    live_link_before_replay_ = link_;
    // A module reset in the recording is spliced one of its own sample periods on, as
    // beltnav-cli does (a 200 Hz recording is not spliced at 100 Hz's step).
    DeviceLinkSettings link_settings;
    if (const double rate_hz = replay->header().sample_rate_hz;
        std::isfinite(rate_hz) && rate_hz > 0.0)
        link_settings.nominal_period_s = 1.0 / rate_hz;
    replay_link_ = std::make_unique<DeviceLink>(link_settings);
    replay_ = std::move(replay);
    connectLink(replay_link_.get());
    replay_link_->setTransport(replay_.get());
    connect(replay_.get(), &ReplayTransport::progress, this, &LiveProcessor::replayProgress);
    connect(replay_.get(), &ReplayTransport::finished, this, [this] {
        if (!replay_)
            return;
        // The link decodes what the transport handed over synchronously; nothing is pending.
        emit replayProgress(replay_->duration_s(), replay_->duration_s());
        emit replayFinished();
    });
    reset();
    replay_->resume();
}

void LiveProcessor::setReplaySpeed(double speed) {
    if (replay_)
        replay_->setSpeed(speed);
}

void LiveProcessor::stopReplay() {
    if (replay_)
        endReplay();
}

void LiveProcessor::endReplay() {
    DeviceLink* back = live_link_before_replay_;
    live_link_before_replay_ = nullptr;
    connectLink(back);
    if (replay_link_)
        replay_link_->setTransport(nullptr);
    // Ended now, not at the deferred delete: a nested event loop (a message box about the
    // next file) would otherwise let it play on, reporting progress and its end.
    disconnect(replay_.get(), nullptr, this, nullptr);
    replay_->close();
    // The transport may be inside its own signal (finished); delete it later.
    replay_.release()->deleteLater();
    replay_link_.release()->deleteLater();
    if (live_calibration_) {
        calibration_ = *live_calibration_;
        live_calibration_.reset();
        calibration_source_ = CalibrationSource::kLive;
    }
    reset();
}

}  // namespace beltnav::device
