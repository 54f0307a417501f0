// Sensor-to-body mounting rotations and the up-axis detection from the initial stand.
#include "beltnav/core/mounting.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>

namespace beltnav::core {

namespace {

constexpr std::array<SensorAxis, 6> kAllAxes = {SensorAxis::PosX, SensorAxis::NegX,
                                                SensorAxis::PosY, SensorAxis::NegY,
                                                SensorAxis::PosZ, SensorAxis::NegZ};

int axisIndex(SensorAxis a) {
    return static_cast<int>(a) / 2;
}
bool axisNegative(SensorAxis a) {
    return (static_cast<int>(a) % 2) != 0;
}

std::string lower(std::string_view s) {
    std::string out(s);
    std::transform(out.begin(), out.end(), out.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return out;
}

}  // namespace

Vec3 axisVector(SensorAxis axis) {
    Vec3 v = Vec3::Zero();
    v[axisIndex(axis)] = axisNegative(axis) ? -1.0 : 1.0;
    return v;
}

std::string_view axisName(SensorAxis axis) {
    static constexpr std::array<std::string_view, 6> kNames = {"+x", "-x", "+y", "-y", "+z", "-z"};
    return kNames[static_cast<std::size_t>(axis)];
}

std::optional<SensorAxis> parseAxis(std::string_view name) {
    const std::string s = lower(name);
    for (SensorAxis a : kAllAxes) {
        if (s == axisName(a))
            return a;
    }
    return std::nullopt;
}

bool axesParallel(SensorAxis a, SensorAxis b) {
    return axisIndex(a) == axisIndex(b);
}

std::optional<Mounting> Mounting::fromAxes(SensorAxis up, SensorAxis forward) {
    if (axesParallel(up, forward))
        return std::nullopt;
    const Vec3 u = axisVector(up);
    const Vec3 f = axisVector(forward);
    Mounting m;
    // Rows are the body axes seen from the sensor; left = up × forward keeps it right-handed.
    m.r_.row(0) = f.transpose();
    m.r_.row(1) = u.cross(f).transpose();
    m.r_.row(2) = u.transpose();
    m.up_ = up;
    m.forward_ = forward;
    m.axis_aligned_ = true;
    return m;
}

std::optional<Mounting> Mounting::fromMatrix(const Mat3& body_from_sensor) {
    constexpr double kTol = 1e-6;
    if (!body_from_sensor.allFinite())
        return std::nullopt;
    if ((body_from_sensor * body_from_sensor.transpose() - Mat3::Identity()).cwiseAbs().maxCoeff() >
            kTol ||
        std::abs(body_from_sensor.determinant() - 1.0) > kTol)
        return std::nullopt;
    // An axis-aligned matrix keeps its name.
    for (const Mounting& m : allAxisAligned()) {
        if ((m.r_ - body_from_sensor).cwiseAbs().maxCoeff() <= kTol)
            return m;
    }
    Mounting m;
    m.r_ = body_from_sensor;
    m.axis_aligned_ = false;
    return m;
}

std::optional<Mounting> Mounting::parse(std::string_view name) {
    const std::string s = lower(name);
    constexpr std::string_view kUp = "-up";
    constexpr std::string_view kForward = "-forward";
    // "+x-up+y-forward": sign+axis, "-up", sign+axis, "-forward".
    if (s.size() != 2 + kUp.size() + 2 + kForward.size())
        return std::nullopt;
    if (s.compare(2, kUp.size(), kUp) != 0 || s.compare(4 + kUp.size(), kForward.size(), kForward))
        return std::nullopt;
    const auto up = parseAxis(std::string_view(s).substr(0, 2));
    const auto fwd = parseAxis(std::string_view(s).substr(2 + kUp.size(), 2));
    if (!up || !fwd)
        return std::nullopt;
    return fromAxes(*up, *fwd);
}

std::array<Mounting, 24> Mounting::allAxisAligned() {
    std::array<Mounting, 24> out;
    std::size_t i = 0;
    for (SensorAxis up : kAllAxes) {
        for (SensorAxis fwd : kAllAxes) {
            if (auto m = fromAxes(up, fwd))
                out[i++] = *m;
        }
    }
    return out;
}

std::string Mounting::name() const {
    if (!axis_aligned_)
        return "custom";
    std::string s(axisName(up_));
    s += "-up";
    s += axisName(forward_);
    s += "-forward";
    return s;
}

UpAxisDetector::UpAxisDetector(const UpAxisDetectorSettings& settings) : settings_(settings) {}

void UpAxisDetector::reset() {
    sum_.setZero();
    n_ = 0;
    t0_s_ = 0.0;
    done_ = false;
    result_ = UpAxisDetection{};
}

bool UpAxisDetector::update(double t_s, const Vec3& accel_mps2) {
    if (done_)
        return true;
    if (n_ == 0)
        t0_s_ = t_s;
    sum_ += accel_mps2;
    ++n_;
    if (t_s - t0_s_ >= settings_.duration_s)
        finish();
    return done_;
}

void UpAxisDetector::finish() {
    if (done_)
        return;
    done_ = true;
    if (n_ == 0)
        return;
    result_ = detect(sum_ / static_cast<double>(n_));
    result_.samples = n_;
}

UpAxisDetection UpAxisDetector::detect(const Vec3& mean_accel_mps2) {
    UpAxisDetection d;
    d.mean_accel_mps2 = mean_accel_mps2;
    const double norm = mean_accel_mps2.norm();
    if (!(norm > 0.0) || !std::isfinite(norm))
        return d;
    Eigen::Index k = 0;
    mean_accel_mps2.cwiseAbs().maxCoeff(&k);
    const bool neg = mean_accel_mps2[k] < 0.0;
    d.up = static_cast<SensorAxis>(2 * static_cast<int>(k) + (neg ? 1 : 0));
    for (SensorAxis f : {SensorAxis::PosX, SensorAxis::PosY, SensorAxis::PosZ}) {
        if (!axesParallel(f, d.up)) {
            d.forward = f;
            break;
        }
    }
    d.tilt_rad = std::acos(std::clamp(std::abs(mean_accel_mps2[k]) / norm, -1.0, 1.0));
    d.mounting = *Mounting::fromAxes(d.up, d.forward);
    const Vec3 up_body = d.mounting.toBody(mean_accel_mps2) / norm;
    const Mat3 level =
        Eigen::Quaterniond::FromTwoVectors(up_body, Vec3::UnitZ()).normalized().toRotationMatrix();
    if (auto m = Mounting::fromMatrix(level * d.mounting.bodyFromSensor()))
        d.levelled = *m;
    else
        d.levelled = d.mounting;
    d.valid = true;
    return d;
}

}  // namespace beltnav::core
