#!/usr/bin/env python3
"""Median a3D peak-to-peak per step, real walks against the virtual walker (decisions.md,
sessions 21 and 22; the loading dip of docs/simulator.md is fitted to these figures). a3D is
smoothed by a 0.1 s moving average, as the step detector does; a step is the span between two
consecutive reference (or true) initial contacts.

usage: tools/gait_amplitude.py BELTNAV_CLI [DATA_DIR]
  BELTNAV_CLI  the built beltnav-cli (simulates the line walk at each speed)
  DATA_DIR     the mobgap-lowerback folder (default ../shared/data/mobgap-lowerback)
"""
import csv
import glob
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile


def smoothed_norm(path, rate_hz=100.0):
    t, a = [], []
    with open(path) as f:
        rows = csv.reader(f)
        next(rows)
        for r in rows:
            t.append(float(r[0]))
            a.append(math.sqrt(sum(float(v) ** 2 for v in r[1:4])))
    n = max(1, round(0.1 * rate_hz))
    out, acc = [], 0.0
    for i, v in enumerate(a):
        acc += v
        if i >= n:
            acc -= a[i - n]
        out.append(acc / min(i + 1, n))
    return t[0] if t else 0.0, out


def step_swings(a, t0, contacts, rate_hz=100.0):
    swings = []
    for c0, c1 in zip(contacts, contacts[1:]):
        seg = a[int((c0 - t0) * rate_hz):int((c1 - t0) * rate_hz) + 1]
        if len(seg) > 3:
            swings.append(max(seg) - min(seg))
    return swings


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    cli = sys.argv[1]
    here = os.path.dirname(os.path.abspath(__file__))
    data = sys.argv[2] if len(sys.argv) > 2 else os.path.join(
        here, '..', '..', 'shared', 'data', 'mobgap-lowerback')
    print('real walks: speed, cadence, step, median a3D p-p')
    rows = []
    for path in sorted(glob.glob(os.path.join(data, '*.csv'))):
        t0, a = smoothed_norm(path)
        with open(path[:-4] + '.truth.json') as f:
            truth = json.load(f)
        for bout in truth['walking_bouts']:
            ic = bout['initial_contacts_s']
            swings = step_swings(a, t0, ic)
            if len(ic) > 3 and swings:
                period = statistics.median([b - a_ for a_, b in zip(ic, ic[1:])])
                v = bout['walking_speed_mps']
                rows.append((v, 1.0 / period, v * period, statistics.median(swings),
                             os.path.basename(path)[:-4]))
    for r in sorted(rows):
        print('  %.2f m/s  %.2f Hz  %.2f m  %.2f m/s^2  %s' % r)
    print('virtual walker (line walk, perfect errors): speed, cadence, step, median a3D p-p')
    with tempfile.TemporaryDirectory() as tmp:
        for v in ('0.3', '0.4', '0.5', '0.7', '1.0', '1.3'):
            rec, truth_path, samples = (os.path.join(tmp, 'w' + s) for s in
                                        ('.bnrec', '.json', '.csv'))
            subprocess.run([cli, 'simulate', 'line', '--speed', v, '--errors', 'perfect',
                            '--out', rec, '--truth', truth_path, '--samples-csv', samples],
                           check=True)
            t0, a = smoothed_norm(samples)
            with open(truth_path) as f:
                truth = json.load(f)
            swings = step_swings(a, t0, [s['t_s'] for s in truth['steps']])
            print('  %s m/s  %.2f Hz  %.2f m  %.2f m/s^2' % (
                v, truth['step_frequency_hz'], truth['step_length_m'],
                statistics.median(swings)))


if __name__ == '__main__':
    main()
