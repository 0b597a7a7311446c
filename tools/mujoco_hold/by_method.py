"""SR_hold per method, by the project's hold test and by the MuJoCo cross-check.

Input: the dataset folder written by the `export_run_as_dataset` example of grasp-eval (one
file per scene and method of an evaluation run, `generator.method` naming the method) and the
`--out` JSON of `hold_check.py` run on that folder. Prints, per method, the number of grasps,
SR_hold by the project's rapier test (the run's own verdicts), SR_hold by MuJoCo, their
agreement and Cohen's kappa, and MuJoCo's failure reasons.

    python3 tools/mujoco_hold/by_method.py RUN_DATASET_DIR mj_run.json
"""

import argparse
import collections
import json

from hold_check import dataset_files, kappa


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dataset", help="folder written by export_run_as_dataset")
    ap.add_argument("verdicts", help="the --out JSON of hold_check.py on that folder")
    a = ap.parse_args()
    method_of = {}
    for path in dataset_files(a.dataset):
        with open(path) as fh:
            data = json.load(fh)
        method_of[data["object"]["id"]] = data["generator"]["method"]
    with open(a.verdicts) as fh:
        objects = json.load(fh)["objects"]
    pairs = collections.defaultdict(list)
    failures = collections.defaultdict(collections.Counter)
    for o in objects:
        m = method_of.get(o["id"])
        if m is None:
            raise SystemExit(f"{o['id']}: not in {a.dataset}")
        for g in o["grasps"]:
            pairs[m].append((g["label"], g["mujoco"]))
            if g["mujoco_failure"]:
                failures[m][g["mujoco_failure"].split(" ")[0]] += 1
    print("| method | grasps | SR_hold (project) | SR_hold (MuJoCo) | agreement | κ | MuJoCo failures |")
    print("|---|---|---|---|---|---|---|")
    for m in sorted(pairs):
        p = pairs[m]
        n = len(p)
        agree, k = kappa(p)
        fails = ", ".join(f"{k2} {v}" for k2, v in failures[m].most_common())
        print(f"| {m} | {n} | {100 * sum(x for x, _ in p) / n:.1f} % | "
              f"{100 * sum(y for _, y in p) / n:.1f} % | {100 * agree:.1f} % | {k:.3f} | {fails} |")


if __name__ == "__main__":
    main()
