#!/usr/bin/python3
# Planning a sortie with radreg from Python: would this geometry let us
# estimate the pitch bias of the ships' INS?
#
# Starting from the paper's scenario (problems/chen2012.json: two ships, one
# target), we sweep the ships' separation and their common heading, simulate
# each geometry (radreg.simulate) and ask radreg.observe what the data would
# determine, at the prior mean, without solving. The std of R1's pitch bias
# from the observability report's covariance is plotted against the
# separation, one curve per heading, into a PNG.
#
#   PYTHONPATH=build/python /usr/bin/python3 docs/plan_sortie.py [--quick] [--out plan_sortie.png]
#
# (After `cmake --install build` the PYTHONPATH is not needed.) --quick is
# the small sweep the test suite runs so that this example cannot rot.
import argparse
import copy
import json
import math
import os

import matplotlib

matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt  # noqa: E402

import radreg  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
ap = argparse.ArgumentParser()
ap.add_argument("--quick", action="store_true", help="a small sweep (the test's)")
ap.add_argument("--out", default="plan_sortie.png")
ap.add_argument("--problem", default=os.path.join(HERE, "..", "problems", "chen2012.json"))
args = ap.parse_args()

with open(args.problem, encoding="utf-8") as f:
    base = json.load(f)

# The sweep: separation of R2 from R1 (km, along the paper's R1 -> R2
# bearing) and the heading both ships steam at (degrees from north, at the
# paper's speed).
separations_km = [10, 45] if args.quick else [5, 10, 20, 30, 45, 60, 80]
headings_deg = [45, 135] if args.quick else [0, 45, 90, 135]
if args.quick:
    base["scans"] = 30  # a shorter sortie: the test only checks that it all runs

r1, r2 = base["radars"][0]["platform"], base["radars"][1]["platform"]
# The paper's R1 -> R2 direction, on a local flat approximation (enough to
# lay out a plan; radreg itself works on the WGS-84 ellipsoid).
metres_per_deg_lat = 111132.0
metres_per_deg_lon = 111320.0 * math.cos(math.radians(r1["lat_deg"]))
north = (r2["lat_deg"] - r1["lat_deg"]) * metres_per_deg_lat
east = (r2["lon_deg"] - r1["lon_deg"]) * metres_per_deg_lon
bearing = math.atan2(east, north)
speed = math.hypot(*r1["enu_velocity_mps"][:2])

results = {}  # heading -> [std of pitch per separation]
for heading in headings_deg:
    stds = []
    for d_km in separations_km:
        problem = copy.deepcopy(base)
        p1, p2 = problem["radars"][0]["platform"], problem["radars"][1]["platform"]
        p2["lat_deg"] = p1["lat_deg"] + d_km * 1000.0 * math.cos(bearing) / metres_per_deg_lat
        p2["lon_deg"] = p1["lon_deg"] + d_km * 1000.0 * math.sin(bearing) / metres_per_deg_lon
        v = [speed * math.sin(math.radians(heading)), speed * math.cos(math.radians(heading)), 0.0]
        p1["enu_velocity_mps"] = v
        p2["enu_velocity_mps"] = list(v)
        # One simulated run of this geometry: the DataFrames of a run folder.
        run = radreg.simulate(problem, 0)
        # What the data would determine, at the prior mean, without solving.
        obs = radreg.observe(run["plots"], run["sensors"])
        cov, names = obs.covariance
        i = names.index("R1.pitch_deg")
        stds.append(math.sqrt(cov[i, i]))
        print(f"heading {heading:3d} deg, separation {d_km:3d} km: std(R1.pitch) = {stds[-1]:.4f} deg "
              f"(observability rank {obs.observability['rank']} of {obs.observability['parameters']})")
    results[heading] = stds

# The plot: below the prior's std (2 deg) the data say something about pitch.
fig, ax = plt.subplots(figsize=(7, 4.5))
for heading, stds in results.items():
    ax.plot(separations_km, stds, marker="o", label=f"heading {heading}°")
prior = base["radars"][0]["prior"]["std"]["pitch_deg"]
ax.axhline(prior, color="grey", linestyle="--", label=f"prior std {prior}°")
ax.set_xlabel("separation of the ships (km)")
ax.set_ylabel("std of R1 pitch bias (deg)")
ax.set_yscale("log")
ax.set_title("Would this sortie determine the INS pitch bias?")
ax.legend()
fig.tight_layout()
fig.savefig(args.out, dpi=100)
print(f"wrote {args.out}")
