#!/usr/bin/env python3
"""Writes a large asynchronous sortie as a problem file (SPEC §5.3).

chen2012_async's two ships (noise, biases, clock offsets +0.3 / -0.2 s,
prior) with no range limit, scanning every 0.96 s and 1.2 s (its 4.8 s and
6 s scaled to a 1 s problem interval so that the sortie lasts `scans`
seconds), and `aircraft` aircraft 20-150 km out, 2-10 km high, flying
100-300 m/s on a random heading, manoeuvring (motion noise 1, 1, 0.1 m/s^2,
simulated and assumed). 200 aircraft x 1000 scans is ~3.75e5 plots: the
size of tools/bench's BM_TrajectorySortie (whose aircraft come from the C++
generator of bench_support.h; these are drawn here, with the same
distributions, from `--seed`).

  tools/sortie_problem.py --aircraft 200 --scans 1000 > sortie.json
"""
import argparse
import json
import math
import pathlib
import random
import sys


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--aircraft", type=int, default=200)
    parser.add_argument("--scans", type=int, default=1000)
    parser.add_argument("--seed", type=int, default=20120406, help="seed of the aircraft's draw")
    parser.add_argument("--base", default=str(pathlib.Path(__file__).resolve().parent.parent / "problems" /
                                               "chen2012_async.json"))
    args = parser.parse_args()
    p = json.loads(pathlib.Path(args.base).read_text())
    scale = 1.0 / p["scan_interval_s"]  # every interval scaled to a 1 s problem interval
    p["name"] = f"sortie_{args.aircraft}_{args.scans}"
    p["description"] = (f"{args.aircraft} manoeuvring aircraft seen by chen2012_async's ships for {args.scans} s "
                        "(tools/sortie_problem.py)")
    p["scans"] = args.scans
    p["scan_interval_s"] = p["scan_interval_s"] * scale
    for r in p["radars"]:
        r["scan_interval_s"] = r["scan_interval_s"] * scale
        r["scan_phase_s"] = r["scan_phase_s"] * scale
        r.pop("max_range_m", None)
    rng = random.Random(args.seed)
    targets = []
    for j in range(args.aircraft):
        bearing, distance = 2 * math.pi * rng.random(), 20000 + 130000 * rng.random()
        heading, speed = 2 * math.pi * rng.random(), 100 + 200 * rng.random()
        height = 2000 + 8000 * rng.random()
        targets.append({
            "id": f"T{j + 1}",
            "enu_state": [round(distance * math.sin(bearing), 3), round(speed * math.sin(heading), 3),
                          round(distance * math.cos(bearing), 3), round(speed * math.cos(heading), 3),
                          round(height, 3), 0],
            "accel_noise_mps2": [1, 1, 0.1],
        })
    p["targets"] = targets
    json.dump(p, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
