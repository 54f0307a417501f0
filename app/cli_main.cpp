// beltnav-cli: the headless front end (track, fit-k, calibrate, simulate, evaluate, import).
#include <QCoreApplication>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <exception>

#include "cli_commands.h"

namespace {

constexpr const char* kHelp =
    "Usage: beltnav-cli COMMAND [ARGS...]\n"
    "\n"
    "Pedestrian dead reckoning for the beltnav belt IMU, without the GUI.\n"
    "\n"
    "Commands:\n"
    "  track INPUT [--calibration FILE] [--k K | --profile FILE] [--mount auto|NAME]\n"
    "        [--json OUT] [--csv OUT] [--no-steps]\n"
    "      Steps, distance, final position and heading change of a beltnav recording or a CSV\n"
    "      whose header names the columns with units (t_s, acc_x_mps2, gyr_x_radps, ...).\n"
    "      JSON to stdout unless --json. --mount auto finds the up axis from the initial\n"
    "      stand; NAME is a mounting such as +z-up+x-forward.\n"
    "  fit-k --distance METRES [--distance ...] INPUT... [--fixed | --fit-exponent]\n"
    "        [--calibration FILE] [--mount auto|NAME] [--profile-out FILE] [--name NAME]\n"
    "        [--json OUT]\n"
    "      K of SL = K(f)*(amax - amin)^p, p = 1/4, from walks of known length (one distance\n"
    "      for all or one per walk); K(f) when the walks differ in speed: a line in the\n"
    "      step frequency from two paces, K at each pace from three or more (--fixed: K\n"
    "      only; --fit-exponent: a fixed K and the exponent p, from walks of different\n"
    "      paces). Prints {\"k\": ...}; --profile-out writes a walker profile.\n"
    "  calibrate RECORDING --out FILE [--table-rate DPS]\n"
    "      Calibration file (as the GUI exports) from a recorded calibration session: six\n"
    "      still poses (accelerometer A^-1 and b), the gyro bias at rest, the rate-table\n"
    "      plateaus (gyro A^-1; table rate +-DPS, default 90) and a warm-up (temperature\n"
    "      polynomials), each when the session has it.\n"
    "  simulate SCENARIO --out RECORDING [--truth TRUTH.json] [--seed N] [--speed MPS]\n"
    "        [--leg M] [--errors perfect|typical] [--rate HZ] [--calibration-out FILE]\n"
    "        [--samples-csv OUT]\n"
    "      The virtual belt module: SCENARIO is a scenario JSON (docs/simulator.md) or\n"
    "      line (14.7 m), rectangle (25.2 m x 7 m), six-poses.\n"
    "  evaluate RESULT.json TRUTH.json [--rule beltnav|mobilise-d] [--tolerance S]\n"
    "        [--json OUT]\n"
    "      Step precision/recall, distance, RMS position and closure errors of a track\n"
    "      result against a simulator truth or a mobgap .truth.json. Steps pair greedily\n"
    "      within 0.3 s (beltnav), or as Mobilise-D scores: mutual nearest within 0.5 s.\n"
    "  import CSV --out RECORDING [--temperature DEGC] [--json REPORT]\n"
    "      A third-party IMU walk (a CSV as track reads it, already in SI) as a beltnav\n"
    "      recording, quantised with the belt module's datasheet scales and ranges, for\n"
    "      the workstation's replay. The header carries the identity calibration.\n"
    "\n"
    "Options: --help, --version. Exit status 0 on success, 1 for an unusable input,\n"
    "2 for wrong arguments, 130 for an import or simulate stopped by Ctrl-C or\n"
    "SIGTERM. See docs/cli.md.\n";

int run(const QString& command, const QStringList& args) {
    if (command == QLatin1String("track"))
        return beltnav::cli::runTrack(args);
    if (command == QLatin1String("fit-k"))
        return beltnav::cli::runFitK(args);
    if (command == QLatin1String("calibrate"))
        return beltnav::cli::runCalibrate(args);
    if (command == QLatin1String("simulate"))
        return beltnav::cli::runSimulate(args);
    if (command == QLatin1String("evaluate"))
        return beltnav::cli::runEvaluate(args);
    if (command == QLatin1String("import"))
        return beltnav::cli::runImport(args);
    std::fprintf(stderr, "beltnav-cli: unknown command '%s' (try beltnav-cli --help)\n",
                 qPrintable(command));
    return beltnav::cli::kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
    QCoreApplication app(argc, argv);
    QCoreApplication::setApplicationName(QStringLiteral("beltnav-cli"));
    QCoreApplication::setApplicationVersion(QStringLiteral(BELTNAV_VERSION));
    QStringList args = QCoreApplication::arguments().mid(1);
    if (args.isEmpty()) {
        std::fputs(kHelp, stderr);
        return beltnav::cli::kExitUsage;
    }
    const QString command = args.takeFirst();
    if (command == QLatin1String("--help") || command == QLatin1String("-h") ||
        command == QLatin1String("help") || args.contains(QStringLiteral("--help"))) {
        std::fputs(kHelp, stdout);
        return 0;
    }
    if (command == QLatin1String("--version")) {
        std::printf("beltnav-cli %s\n", BELTNAV_VERSION);
        return 0;
    }
    beltnav::cli::setCommandName(command);
    try {
        const int rc = run(command, args);
        // What went to stdout is the result: a full disk or a closed pipe is a failure too.
        if (rc == 0 && (std::fflush(stdout) != 0 || std::ferror(stdout))) {
            std::fprintf(stderr, "beltnav-cli %s: cannot write to standard output (%s)\n",
                         qPrintable(command), std::strerror(errno));
            return beltnav::cli::kExitInput;
        }
        return rc;
    } catch (const beltnav::cli::CliError& e) {
        std::fprintf(stderr, "beltnav-cli %s: %s\n", qPrintable(command), e.what());
        return e.code;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "beltnav-cli %s: %s\n", qPrintable(command), e.what());
        return beltnav::cli::kExitInput;
    }
}
