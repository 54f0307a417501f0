// The sample pattern of the recording tests: frame k of a made-up 100 Hz stream, the same in
// test_recording.cpp and in recording_writer_child.cpp (the child process the test kills
// mid-write), so the test can tell which of the child's samples survived.
#pragma once

#include <cstdint>

#include "beltnav/device/protocol.h"

namespace beltnav::test {

inline device::SampleFrame recordingSampleAt(std::uint32_t k) {
    device::SampleFrame s;
    s.sequence = k;
    s.device_time_us = 1'000'000ull + 10'000ull * k;
    for (int a = 0; a < 3; ++a) {
        s.accel_lsb[a] = static_cast<std::int16_t>((k * 7 + static_cast<unsigned>(a) * 13) % 500);
        s.gyro_lsb[a] = static_cast<std::int16_t>(static_cast<int>(k % 300) - 150 + a);
    }
    s.temperature_lsb = static_cast<std::int16_t>(-13200 + static_cast<int>(k % 50));
    return s;
}

}  // namespace beltnav::test
