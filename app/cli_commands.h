// The beltnav-cli subcommands. Each takes the arguments after its name and returns the exit
// code; bad input throws CliError (cli_common.h), which main() reports.
#pragma once

#include <QJsonObject>
#include <QStringList>
#include <optional>
#include <vector>

#include "cli_common.h"

namespace beltnav::cli {

int runTrack(const QStringList& args);
int runFitK(const QStringList& args);
int runCalibrate(const QStringList& args);
int runSimulate(const QStringList& args);
int runEvaluate(const QStringList& args);
int runImport(const QStringList& args);

/// One run of the pipeline over an input, as `track` does it.
struct TrackRun {
    InputInfo input;
    core::PipelineSettings settings;
    std::vector<core::PdrStep> steps;
    core::PipelineDiagnostics diagnostics;
    double heading_change_rad = 0.0;  ///< integrated yaw from the first to the last sample
};
TrackRun trackInput(const QString& path, const std::optional<device::CalibrationFile>& calibration,
                    const core::PipelineSettings& settings);
/// The `track` JSON document; without the per-step array when `with_steps` is false.
QJsonObject trackJson(const TrackRun& run, bool with_steps = true);
/// The same document as indented JSON text, the step array formatted directly (shortest
/// round-trip numbers): a QJsonObject per step costs more than the whole pipeline.
QByteArray trackJsonText(const TrackRun& run, bool with_steps = true);

}  // namespace beltnav::cli
