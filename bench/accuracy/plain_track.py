#!/usr/bin/env python3
"""The plain reference for the speed figure: the paper's PDR written the simplest way, reading
a CSV (t_s, acc_*_mps2, gyr_*_radps) row by row in pure Python. Same work as `beltnav-cli
track` in outline (|a|, moving average, max/min peaks and zero crossing, Weinberg length,
gyro-integrated heading about the vertical axis, x/y update), none of its engineering (no
mounting detection, ZARU, calibration or step-averaged heading)."""
import csv
import math
import sys


def main(path, k=0.475):
    window = []
    state = "start"
    a_max, a_min = 0.0, 99.0
    heading = 0.0
    x = y = 0.0
    steps = 0
    distance = 0.0
    prev_t = None
    prev_f = None
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        for row in reader:
            t = float(row["t_s"])
            ax, ay, az = float(row["acc_x_mps2"]), float(row["acc_y_mps2"]), float(row["acc_z_mps2"])
            gz = float(row["gyr_z_radps"])
            if prev_t is not None:
                heading += gz * (t - prev_t)
            prev_t = t
            window.append(math.sqrt(ax * ax + ay * ay + az * az))
            if len(window) > 10:
                window.pop(0)
            a = sum(window) / len(window)
            if a > 9.81 + 0.3:
                if state != "max":
                    state, a_max = "max", a
                a_max = max(a_max, a)
            elif a < 9.81 - 0.3:
                if state == "max":
                    state, a_min = "min", a
                if state == "min":
                    a_min = min(a_min, a)
            if state == "min" and prev_f is not None and prev_f < 9.81 <= a:
                length = k * (a_max - a_min) ** 0.25
                x += length * math.cos(heading)
                y += length * math.sin(heading)
                distance += length
                steps += 1
                state = "start"
            prev_f = a
    print('{"steps": %d, "distance_m": %.3f, "final_position_m": [%.3f, %.3f]}' % (steps, distance, x, y))


if __name__ == "__main__":
    main(sys.argv[1])
