// Datasheet conversions of the belt module's ADXL345 and ITG3200 registers to SI.
#include "beltnav/core/sensor_model.h"

namespace beltnav::core {

Vec3 SensorScales::accelSi(const std::int16_t (&lsb)[3]) const {
    return Vec3(lsb[0], lsb[1], lsb[2]) * accel_mps2_per_lsb;
}

Vec3 SensorScales::gyroSi(const std::int16_t (&lsb)[3]) const {
    return Vec3(lsb[0], lsb[1], lsb[2]) * (kDegToRad / gyro_lsb_per_dps);
}

double SensorScales::temperatureDegc(std::int16_t lsb) const {
    return temperature_offset_degc + (lsb - temperature_offset_lsb) / temperature_lsb_per_degc;
}

double SensorScales::temperatureLsb(double t_degc) const {
    return temperature_offset_lsb + (t_degc - temperature_offset_degc) * temperature_lsb_per_degc;
}

}  // namespace beltnav::core
