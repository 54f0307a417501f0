// CSV export and import. The importer maps each header field to (quantity, axis, scale to
// SI) once, so rows are parsed with from_chars and no per-row lookups.
#include "beltnav/device/csv_io.h"

#include <QString>
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <istream>
#include <limits>
#include <ostream>
#include <sstream>
#include <string_view>

#include "beltnav/device/save_file.h"

namespace beltnav::device {

namespace {

constexpr std::string_view kSiColumns =
    "t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyr_x_radps,gyr_y_radps,gyr_z_radps,temp_degc";
constexpr std::string_view kRawColumns =
    ",acc_x_lsb,acc_y_lsb,acc_z_lsb,gyr_x_lsb,gyr_y_lsb,gyr_z_lsb,temp_lsb";

// Target slot of an imported column.
enum Slot : int { kTime = 0, kAccX, kAccY, kAccZ, kGyrX, kGyrY, kGyrZ, kTemp, kSlots, kIgnore };

struct Column {
    int slot = kIgnore;
    double scale = 1.0;
};

std::string_view trim(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '"'))
        s.remove_prefix(1);
    while (!s.empty() &&
           (s.back() == ' ' || s.back() == '\t' || s.back() == '\r' || s.back() == '"'))
        s.remove_suffix(1);
    return s;
}

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out)
        c = static_cast<char>(c >= 'A' && c <= 'Z' ? c - 'A' + 'a' : c);
    return out;
}

// Maps "acc_x_g" to its slot and scale; false with a message for a known quantity in an
// unknown unit. Unknown quantities map to kIgnore.
bool mapColumn(std::string_view raw_name, Column& col, std::string& error) {
    const std::string name = lower(trim(raw_name));
    const auto cut = name.rfind('_');
    col = {};
    if (cut == std::string::npos)
        return true;
    const std::string_view quantity = std::string_view(name).substr(0, cut);
    const std::string_view unit = std::string_view(name).substr(cut + 1);
    if (unit == "lsb")
        return true;  // raw register counts: no scale known here, so not imported
    auto unknownUnit = [&](const char* what, const char* expected) {
        error = "column '" + std::string(trim(raw_name)) + "': unknown " + what + " unit '" +
                std::string(unit) + "' (expected " + expected + ")";
        return false;
    };
    auto axis = [&](std::string_view prefix1, std::string_view prefix2) -> int {
        for (std::string_view p : {prefix1, prefix2}) {
            if (quantity.size() == p.size() + 2 && quantity.substr(0, p.size()) == p &&
                quantity[p.size()] == '_') {
                const char a = quantity[p.size() + 1];
                if (a >= 'x' && a <= 'z')
                    return a - 'x';
            }
        }
        return -1;
    };
    if (quantity == "t" || quantity == "time" || quantity == "timestamp") {
        col.slot = kTime;
        if (unit == "s")
            col.scale = 1.0;
        else if (unit == "ms")
            col.scale = 1e-3;
        else if (unit == "us")
            col.scale = 1e-6;
        else
            return unknownUnit("time", "s, ms or us");
        return true;
    }
    if (const int a = axis("acc", "accel"); a >= 0) {
        col.slot = kAccX + a;
        if (unit == "mps2")
            col.scale = 1.0;
        else if (unit == "g")
            col.scale = core::kStandardGravity_mps2;
        else
            return unknownUnit("acceleration", "mps2 or g");
        return true;
    }
    if (const int a = axis("gyr", "gyro"); a >= 0) {
        col.slot = kGyrX + a;
        if (unit == "radps")
            col.scale = 1.0;
        else if (unit == "dps" || unit == "degps")
            col.scale = core::kDegToRad;
        else
            return unknownUnit("angular rate", "radps, dps or degps");
        return true;
    }
    if (quantity == "temp" || quantity == "temperature") {
        col.slot = kTemp;
        if (unit != "degc")
            return unknownUnit("temperature", "degc");
        return true;
    }
    return true;
}

constexpr const char* kSlotNames[kSlots] = {"time (t_s)", "acc_x", "acc_y", "acc_z",
                                            "gyr_x",      "gyr_y", "gyr_z", "temperature"};

void writeHeader(std::ostream& out, const CsvExportSettings& settings) {
    out << kSiColumns;
    if (settings.raw_columns)
        out << kRawColumns;
    out << '\n';
}

void writeRows(std::ostream& out, std::span<const core::RawSample> samples,
               const CsvExportSettings& settings) {
    const auto old_precision = out.precision(settings.precision);
    for (const core::RawSample& s : samples) {
        const core::Vec3 a = settings.scales.accelSi(s.accel_lsb);
        const core::Vec3 g = settings.scales.gyroSi(s.gyro_lsb);
        out.precision(12);  // time: µs over hours
        out << s.t_s;
        out.precision(settings.precision);
        out << ',' << a.x() << ',' << a.y() << ',' << a.z() << ',' << g.x() << ',' << g.y() << ','
            << g.z() << ',' << settings.scales.temperatureDegc(s.temperature_lsb);
        if (settings.raw_columns) {
            for (std::int16_t v : s.accel_lsb)
                out << ',' << v;
            for (std::int16_t v : s.gyro_lsb)
                out << ',' << v;
            out << ',' << s.temperature_lsb;
        }
        out << '\n';
    }
    out.precision(old_precision);
}

}  // namespace

void writeSamplesCsv(std::ostream& out, std::span<const core::RawSample> samples,
                     const CsvExportSettings& settings) {
    writeHeader(out, settings);
    writeRows(out, samples, settings);
}

bool exportSamplesCsv(const std::string& path, std::span<const core::RawSample> samples,
                      const CsvExportSettings& settings, std::string* error) {
    // Saved whole (a full disk leaves an old file as it was), in blocks of rows: the text of a
    // long walk is never held at once.
    constexpr std::size_t kRowsPerBlock = 8192;  // about 1 MB of text
    FileSaver saver(QString::fromStdString(path));
    std::ostringstream block;
    const auto flush = [&] {
        const std::string text = block.str();
        block.str({});
        return saver.write(text.data(), static_cast<qint64>(text.size()));
    };
    bool ok = saver.open();
    writeHeader(block, settings);
    for (std::size_t i = 0; ok && i < samples.size(); i += kRowsPerBlock) {
        writeRows(block, samples.subspan(i, std::min(kRowsPerBlock, samples.size() - i)), settings);
        ok = flush();
    }
    ok = ok && flush() && saver.commit();
    if (!ok && error)
        *error = saver.errorString().toStdString();
    return ok;
}

bool readImuCsv(std::istream& in, std::vector<core::ImuSample>& samples, std::string* error,
                CsvImportReport* report, const ProgressCallback& progress) {
    auto fail = [&](const std::string& why) {
        if (error)
            *error = why;
        return false;
    };
    // The stream's length, for the fraction read (0 when it cannot seek).
    std::streamoff begin = -1;
    std::streamoff length = 0;
    if (progress) {
        begin = in.tellg();
        if (begin >= 0 && in.seekg(0, std::ios::end)) {
            length = static_cast<std::streamoff>(in.tellg()) - begin;
            in.seekg(begin);
        }
        in.clear();
        if (!progress(0.0))
            return fail("cancelled");
    }
    auto fractionRead = [&]() {
        const std::streamoff at = length > 0 ? static_cast<std::streamoff>(in.tellg()) : -1;
        return at >= begin && length > 0
                   ? std::min(1.0, static_cast<double>(at - begin) / static_cast<double>(length))
                   : 0.0;
    };
    constexpr std::size_t kProgressLines = 8192;
    CsvImportReport rep;
    std::string line;
    if (!std::getline(in, line))
        return fail("empty file: no header line");
    std::vector<Column> columns;
    std::array<int, kSlots> column_of{};
    column_of.fill(-1);
    std::string_view rest(line);
    if (rest.starts_with("\xEF\xBB\xBF"))
        rest.remove_prefix(3);  // the UTF-8 byte order mark spreadsheet exports begin with
    for (int index = 0;; ++index) {
        const auto comma = rest.find(',');
        const std::string_view field = rest.substr(0, comma);
        Column col;
        std::string why;
        if (!mapColumn(field, col, why))
            return fail("header: " + why);
        if (col.slot != kIgnore) {
            if (column_of[static_cast<std::size_t>(col.slot)] >= 0)
                return fail("header: " + std::string(kSlotNames[col.slot]) +
                            " given twice (column '" + std::string(trim(field)) + "')");
            column_of[static_cast<std::size_t>(col.slot)] = index;
        } else {
            rep.ignored_columns.emplace_back(trim(field));
        }
        columns.push_back(col);
        if (comma == std::string_view::npos)
            break;
        rest.remove_prefix(comma + 1);
    }
    std::string missing;
    for (int s = kTime; s < kTemp; ++s) {
        if (column_of[static_cast<std::size_t>(s)] < 0)
            missing += (missing.empty() ? "" : ", ") + std::string(kSlotNames[s]);
    }
    if (!missing.empty())
        return fail("header: missing column(s): " + missing +
                    " (names are <quantity>_<unit>, e.g. t_s, acc_x_mps2, gyr_z_radps)");
    rep.has_temperature = column_of[kTemp] >= 0;

    std::vector<core::ImuSample> out;
    std::array<double, kSlots> values{};
    std::size_t line_no = 1;
    double last_t = -std::numeric_limits<double>::infinity();
    while (std::getline(in, line)) {
        ++line_no;
        if (progress && line_no % kProgressLines == 0 && !progress(fractionRead()))
            return fail("cancelled");
        if (trim(line).empty())
            continue;
        values.fill(core::kNaN);
        std::string_view r(line);
        std::size_t index = 0;
        for (;; ++index) {
            const auto comma = r.find(',');
            if (index >= columns.size())
                return fail("line " + std::to_string(line_no) + ": more fields than the header's " +
                            std::to_string(columns.size()));
            const Column& col = columns[index];
            if (col.slot != kIgnore) {
                const std::string_view field = trim(r.substr(0, comma));
                // from_chars takes no '+', which some exporters write before positive values.
                std::string_view digits = field;
                if (digits.size() > 1 && digits[0] == '+' && digits[1] != '-')
                    digits.remove_prefix(1);
                double v = 0.0;
                const auto [end, ec] =
                    std::from_chars(digits.data(), digits.data() + digits.size(), v);
                if (ec != std::errc() || end != digits.data() + digits.size() || digits.empty())
                    return fail("line " + std::to_string(line_no) + ": '" + std::string(field) +
                                "' is not a number (" + std::string(kSlotNames[col.slot]) + ")");
                v *= col.scale;
                if (!std::isfinite(v))  // nan, inf, or out of range once in SI
                    return fail("line " + std::to_string(line_no) + ": '" + std::string(field) +
                                "' is not a finite number (" + std::string(kSlotNames[col.slot]) +
                                ")");
                values[static_cast<std::size_t>(col.slot)] = v;
            }
            if (comma == std::string_view::npos)
                break;
            r.remove_prefix(comma + 1);
        }
        if (index + 1 != columns.size())
            return fail("line " + std::to_string(line_no) + ": " + std::to_string(index + 1) +
                        " fields, the header has " + std::to_string(columns.size()));
        core::ImuSample s;
        s.t_s = values[kTime];
        if (s.t_s < last_t)
            return fail("line " + std::to_string(line_no) + ": time goes back");
        last_t = s.t_s;
        s.accel_mps2 = core::Vec3(values[kAccX], values[kAccY], values[kAccZ]);
        s.gyro_radps = core::Vec3(values[kGyrX], values[kGyrY], values[kGyrZ]);
        s.temperature_degc = values[kTemp];
        out.push_back(s);
    }
    if (progress && !progress(1.0))
        return fail("cancelled");
    rep.rows = out.size();
    samples = std::move(out);
    if (report)
        *report = std::move(rep);
    return true;
}

bool importImuCsv(const std::string& path, std::vector<core::ImuSample>& samples,
                  std::string* error, CsvImportReport* report, const ProgressCallback& progress) {
    if (std::error_code ec; std::filesystem::is_directory(path, ec)) {
        if (error)
            *error = path + ": is a directory, not a CSV file";
        return false;
    }
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        if (error)
            *error = path + ": cannot open file";
        return false;
    }
    if (!readImuCsv(in, samples, error, report, progress)) {
        if (error)
            *error = path + ": " + *error;
        return false;
    }
    return true;
}

double medianSampleRate_hz(std::span<const core::ImuSample> samples) {
    if (samples.size() < 2)
        return 0.0;
    std::vector<double> dt;
    dt.reserve(samples.size() - 1);
    for (std::size_t i = 1; i < samples.size(); ++i)
        dt.push_back(samples[i].t_s - samples[i - 1].t_s);
    std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
    const double mid = dt[dt.size() / 2];
    return mid > 0.0 ? 1.0 / mid : 0.0;
}

}  // namespace beltnav::device
