#!/usr/bin/env python3
"""Breakdown of a hold_check.py result: where rapier and MuJoCo disagree, and how the
point-contact rapier model (export_hold_check --no-torsion) fares against the same MuJoCo run.

    python3 tools/mujoco_hold/analyse.py mujoco_hold.json EXPORT_DIR
"""

import collections
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hold_check import describe_rapier, print_table, summarise  # noqa: E402


def load_rapier(export, sub, oid):
    path = os.path.join(export, sub, f"{oid}.json")
    if not os.path.exists(path):
        return None
    with open(path) as fh:
        return json.load(fh)["results"]


def main():
    result_path, export = sys.argv[1], sys.argv[2]
    with open(result_path) as fh:
        res = json.load(fh)
    objects = res["objects"]
    print("## rapier label vs MuJoCo")
    print_table(summarise(objects))

    print("\n## disagreements: (kind, rapier failure, MuJoCo failure) -> count")
    counts = collections.Counter()
    for o in objects:
        rapier = load_rapier(export, "rapier", o["id"])
        for g in o["grasps"]:
            if g["label"] != g["mujoco"]:
                rf = describe_rapier(rapier[g["index"]]) if rapier else g.get("rapier_failure")
                counts[(o["kind"], rf, g["mujoco_failure"])] += 1
    for (kind, rf, mf), n in counts.most_common():
        print(f"{n:5d}  {kind:9s} rapier: {str(rf):14s} MuJoCo: {mf}")

    nt_dir = os.path.join(export, "rapier_no_torsion")
    if os.path.isdir(nt_dir):
        swapped = []
        for o in objects:
            rows = load_rapier(export, "rapier_no_torsion", o["id"])
            if rows is None or not o["grasps"]:
                continue
            grasps = []
            for g in o["grasps"]:
                r = rows[g["index"]]
                g2 = dict(g)
                g2["label"] = bool(r and r.get("success"))
                g2["rapier_failure"] = describe_rapier(r)
                grasps.append(g2)
            swapped.append(dict(o, grasps=grasps))
        print("\n## rapier without torsion (pad_patch_radius = 0) vs the same MuJoCo run")
        print_table(summarise(swapped))


if __name__ == "__main__":
    main()
