#!/usr/bin/env python3
"""Issue 20's demo figures: parabola against G2 blends at equal tolerance on both demos.

Runs planner_cli on demo:paper-circle and demo:paper-four-points, each with its parabola blends
and with G2 blends at the parabola's deviation (delta sin(theta/2) / 2: 0.45 mm at 5 degrees,
1 mm at 90 degrees), at servo periods 1 ms and 0.25 ms, and measures from the CSV alone: the
largest joint acceleration and joint jerk over cruise ticks (second and third differences of
q1..q3 over setpoints whose speed is the cruise speed), next to the report's
peak_joint_jerk_mm_s3; and the largest feasible constant speed from a max_feasible run.

Usage: python3 tests/benchmarks/g2_demos.py [PLANNER_CLI] [WORK_DIR]
"""
import csv
import json
import math
import os
import subprocess
import sys

CLI = sys.argv[1] if len(sys.argv) > 1 else 'build/release/apps/planner_cli'
WORK = sys.argv[2] if len(sys.argv) > 2 else '/tmp/steadyfeed-g2-demos'
CASES = [('demo:paper-circle', 0.225 * math.sin(math.pi / 72)),
         ('demo:paper-four-points', 0.5 * math.sin(math.pi / 4))]


def planner(demo, sets, out, report):
    args = [CLI, demo, '-o', out, '--report', report]
    for s in sets:
        args += ['--set', s]
    subprocess.run(args, check=True, capture_output=True)
    return json.load(open(report))


def cruise_peaks(path, ts):
    rows = list(csv.DictReader(open(path)))
    v = [float(r['v']) for r in rows]
    q = [[float(r[k]) for k in ('q1', 'q2', 'q3')] for r in rows]
    vc = max(v)
    cruise = [abs(x - vc) <= 1e-9 * vc for x in v]
    acc = jerk = 0.0
    for k in range(3, len(rows)):
        if all(cruise[k - 2:k + 1]):
            acc = max(acc, max(abs(q[k][i] - 2 * q[k - 1][i] + q[k - 2][i]) for i in range(3)) / ts**2)
        if all(cruise[k - 3:k + 1]):
            jerk = max(jerk, max(abs(q[k][i] - 3 * q[k - 1][i] + 3 * q[k - 2][i] - q[k - 3][i])
                                 for i in range(3)) / ts**3)
    return acc, jerk


def main():
    os.makedirs(WORK, exist_ok=True)
    for demo, tolerance in CASES:
        for shape in ('parabola', 'g2'):
            sets = [] if shape == 'parabola' else ['planner.blend.shape=g2',
                                                   f'planner.blend.tolerance={tolerance!r}']
            line = f'{demo:24s} {shape:8s}'
            jerks = []
            for ts in (1e-3, 2.5e-4):
                tag = f'{demo[5:]}-{shape}-{ts}'
                out, rep = f'{WORK}/{tag}.csv', f'{WORK}/{tag}.json'
                r = planner(demo, sets + [f'planner.servo_period={ts}'], out, rep)
                acc, jerk = cruise_peaks(out, ts)
                jerks.append(jerk)
                if ts == 1e-3:
                    line += f' deviation {r["totals"]["max_deviation_mm"]:.6g} mm, cruise max |qdd| {acc:.6g} mm/s^2,'
                line += f' jerk @{ts * 1e3:g} ms {jerk:.6g} (report {max(r["totals"]["peak_joint_jerk_mm_s3"]):.6g}),'
            feasible = planner(demo, sets + ['planner.speed_policy=max_feasible', 'planner.speed=1000'],
                               os.devnull, f'{WORK}/feasible.json')
            vmax = feasible['runs'][0]['feasibility']['max_feasible_speed_mm_s']
            print(f'{line} jerk 0.25/1 ms {jerks[1] / jerks[0]:.3f}, max feasible speed {vmax:.6g} mm/s')


if __name__ == '__main__':
    main()
