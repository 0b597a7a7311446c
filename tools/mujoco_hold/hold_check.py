#!/usr/bin/env python3
"""Independent MuJoCo cross-check of steer2grasp's rapier hold test (docs/physics.md).

Re-implements the protocol of docs/physics.md in MuJoCo, from the written protocol only:

1. the object is a free body at the origin of its frame, gravity off; the gripper (palm box,
   two finger boxes, GraspGen frame: +Z approach, X closing) sits at the grasp pose, jaws open;
2. open-collision check: the open gripper may penetrate the object by at most 1 mm;
3. closing: each finger on a slide joint, velocity actuator 0.1 m/s with its force capped at
   70 N, the two fingers coupled (an equality constraint q_left = q_right, the mimic); closing
   ends once both fingers are slower than 2 mm/s for 50 ms (at most 1 s), then 0.1 s settling;
4. empty jaws: width within 1 mm of the minimum opening;
5. pulls: 3 N at the centre of mass along +x, -x, +y, -y, +z, -z of the object frame, 0.5 s
   each, one after the other; the grasp holds if the centre of mass stays within 5 cm of its
   position after settling during every pull.

Friction: mu = 0.8, torsional friction mu * (3 pi / 16) * a with the pad patch radius a = 5 mm
(MuJoCo's second friction coefficient, condim 4), the same finite-patch model as the rapier
side but implemented by MuJoCo's own contact solver.

Inputs: a dataset folder written by `steer2grasp data` (single-arm grasps with their `hold`
labels) and the folder written by the Rust exporter
`cargo run --release -p grasp-physics --example export_hold_check -- DATA EXPORT [--rapier]`
(object meshes, the exact convex parts of procedural objects, gripper boxes and optionally
rapier's per-pull results). Each exported part (EXPORT/parts/<id>.json, the same convex pieces
the rapier side collides, which tile the object exactly) becomes one convex mesh geom; without
parts (user meshes), or with --coacd, convex objects are one convex hull and non-convex ones are
decomposed with CoACD (MuJoCo collides convex hulls only).

Output: per-grasp verdicts (JSON), agreement, Cohen's kappa, overall and per object kind.
"""

import argparse
import json
import math
import multiprocessing as mp
import os
import sys
import time

import numpy as np

import mujoco
import trimesh

PULLS = ["+x", "-x", "+y", "-y", "+z", "-z"]
PULL_AXES = {"+x": (0, 1), "-x": (0, -1), "+y": (1, 1), "-y": (1, -1), "+z": (2, 1), "-z": (2, -1)}
HERTZ_LEVER = 3.0 * math.pi / 16.0


def protocol_from_args(a):
    return {
        "mu": a.mu,
        "torsion": 0.0 if a.no_torsion else a.mu * HERTZ_LEVER * a.patch_radius,
        "grip_force": 70.0,
        "closing_speed": 0.1,
        "finger_mass": 0.05,
        "max_close": 1.0,
        "stall_speed": 0.002,
        "stall_duration": 0.05,
        "settle": 0.1,
        "pull_force": 3.0,
        "pull_duration": 0.5,
        "threshold": 0.05,
        "empty_width": 0.001,
        "open_tolerance": 0.001,
        "timestep": a.timestep,
        "stop_at_first_failure": True,
        "force_coacd": a.coacd,
    }


# ----------------------------------------------------------------------------- geometry

def convex_parts(mesh_path, cache_path, convex_fill=0.98):
    """Convex pieces of the object mesh: its hull if it fills >= 98 % of it, else CoACD."""
    if os.path.exists(cache_path):
        with np.load(cache_path, allow_pickle=True) as z:
            return list(z["parts"]), str(z["method"])
    mesh = trimesh.load(mesh_path, force="mesh", process=True)
    hull = mesh.convex_hull
    fill = mesh.volume / hull.volume
    if fill >= convex_fill:
        parts, method = [np.asarray(hull.vertices)], "hull"
    else:
        import coacd

        coacd.set_log_level("error")
        pieces = coacd.run_coacd(
            coacd.Mesh(np.asarray(mesh.vertices), np.asarray(mesh.faces)),
            threshold=0.03,
            max_convex_hull=24,
            preprocess_mode="off",  # the meshes are watertight already
            mcts_iterations=60,
            mcts_nodes=10,
            seed=0,
        )
        parts, method = [np.asarray(v) for v, _ in pieces], f"coacd({len(pieces)})"
    np.savez(cache_path, parts=np.array(parts, dtype=object), method=method)
    return parts, method


def exported_parts(parts_path):
    """The exporter's exact convex parts (lists of points, object frame), or None."""
    if not os.path.exists(parts_path):
        return None
    with open(parts_path) as fh:
        parts = [np.asarray(p, dtype=float) for p in json.load(fh)["parts"]]
    return parts, f"exact({len(parts)})"


def mass_properties(mesh_path, mass):
    mesh = trimesh.load(mesh_path, force="mesh", process=True)
    density = mass / mesh.volume
    mesh.density = density
    return np.asarray(mesh.center_mass), np.asarray(mesh.moment_inertia)


def fmt(v):
    return " ".join(f"{x:.9g}" for x in v)


def model_xml(parts, com, inertia, mass, gripper, proto):
    fr = f"{proto['mu']} {proto['torsion']:.9g} 0"
    condim = 4 if proto["torsion"] > 0 else 3
    assets = "\n".join(
        f'<mesh name="part{i}" vertex="{fmt(np.asarray(p).ravel())}"/>' for i, p in enumerate(parts)
    )
    obj_geoms = "\n".join(
        f'<geom type="mesh" mesh="part{i}" contype="1" conaffinity="2"/>' for i in range(len(parts))
    )
    i = inertia
    full = fmt([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])
    palm = gripper["palm"]
    h = gripper["finger_half_extents"]
    lo, hi = 0.5 * gripper["min_opening"], 0.5 * gripper["max_opening"]
    fz = gripper["finger_center_z"]
    fmass = proto["finger_mass"]
    # Velocity servo whose output at a standstill is exactly the cap: it closes at the closing
    # speed in free motion without saturating (a saturated 70 N on a 50 g finger would be
    # integrated explicitly and chatter), and presses with the grip force once blocked.
    kv = proto["grip_force"] / proto["closing_speed"]
    f = proto["grip_force"]

    def finger(name, side):
        return f"""
      <body name="{name}" pos="0 0 {fz}">
        <joint name="j_{name}" type="slide" axis="{side} 0 0" range="{lo} {hi}" limited="true"
               solreflimit="0.002 1" solimplimit="0.95 0.99 0.001"/>
        <geom type="box" size="{fmt(h)}" pos="{side * h[0]} 0 0" mass="{fmass}"
              contype="2" conaffinity="1"/>
      </body>"""

    return f"""
<mujoco model="hold_check">
  <compiler angle="radian" boundmass="1e-6" boundinertia="1e-12"/>
  <option timestep="{proto['timestep']}" gravity="0 0 0" integrator="implicitfast"
          cone="elliptic" impratio="10" solver="Newton" iterations="100" tolerance="1e-10"/>
  <default>
    <geom condim="{condim}" friction="{fr}" solref="0.002 1" solimp="0.95 0.99 0.001"/>
  </default>
  <asset>
{assets}
  </asset>
  <worldbody>
    <body name="object">
      <freejoint name="object_free"/>
      <inertial pos="{fmt(com)}" mass="{mass}" fullinertia="{full}"/>
{obj_geoms}
    </body>
    <body name="palm" mocap="true">
      <geom type="box" size="{fmt(palm['half_extents'])}" pos="{fmt(palm['center'])}"
            contype="2" conaffinity="1"/>
{finger("left", 1)}
{finger("right", -1)}
    </body>
  </worldbody>
  <equality>
    <joint joint1="j_left" joint2="j_right" polycoef="0 1 0 0 0" solref="0.002 1"/>
  </equality>
  <actuator>
    <velocity joint="j_left" kv="{kv}" forcelimited="true" forcerange="{-f} {f}" ctrlrange="-1 1"/>
    <velocity joint="j_right" kv="{kv}" forcelimited="true" forcerange="{-f} {f}" ctrlrange="-1 1"/>
  </actuator>
</mujoco>"""


# ----------------------------------------------------------------------------- protocol

def rot_to_quat(r):
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(r, dtype=float).ravel())
    return q


class HoldSim:
    def __init__(self, parts, com, inertia, mass, gripper, proto):
        self.proto = proto
        self.gripper = gripper
        self.m = mujoco.MjModel.from_xml_string(model_xml(parts, com, inertia, mass, gripper, proto))
        self.d = mujoco.MjData(self.m)
        m = self.m
        self.obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
        self.palm_mocap = m.body_mocapid[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "palm")]
        self.jl = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "j_left")
        self.jr = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "j_right")
        self.ql, self.qr = m.jnt_qposadr[self.jl], m.jnt_qposadr[self.jr]
        self.vl, self.vr = m.jnt_dofadr[self.jl], m.jnt_dofadr[self.jr]
        self.obj_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] == self.obj]
        self.grip_geoms = [g for g in range(m.ngeom) if m.geom_bodyid[g] != self.obj]

    def reset(self, pose):
        m, d = self.m, self.d
        mujoco.mj_resetData(m, d)
        d.mocap_pos[self.palm_mocap] = pose[:3, 3]
        d.mocap_quat[self.palm_mocap] = rot_to_quat(pose[:3, :3])
        half_open = 0.5 * self.gripper["max_opening"]
        d.qpos[self.ql] = half_open
        d.qpos[self.qr] = half_open
        d.ctrl[:] = 0.0
        mujoco.mj_forward(m, d)

    def open_collision(self):
        tol = self.proto["open_tolerance"]
        fromto = np.zeros(6)
        for g in self.grip_geoms:
            for o in self.obj_geoms:
                dist = mujoco.mj_geomDistance(self.m, self.d, g, o, 0.01, fromto)
                if dist < -tol:
                    return True
        return False

    def width(self):
        return self.d.qpos[self.ql] + self.d.qpos[self.qr]

    def com(self):
        return self.d.xipos[self.obj].copy()

    def run(self, pose):
        p, m, d = self.proto, self.m, self.d
        self.reset(pose)
        out = {"open_collision": False, "closed_width": None, "failure": None, "pulls": []}
        if self.open_collision():
            out["open_collision"] = True
            out["failure"] = "open_collision"
            return out
        dt = m.opt.timestep
        steps = lambda t: max(1, int(round(t / dt)))
        d.ctrl[:] = -p["closing_speed"]
        slow, stall = 0, steps(p["stall_duration"])
        for k in range(steps(p["max_close"])):
            mujoco.mj_step(m, d)
            fastest = max(abs(d.qvel[self.vl]), abs(d.qvel[self.vr]))
            if k >= 2 and fastest < p["stall_speed"]:
                slow += 1
                if slow >= stall:
                    break
            else:
                slow = 0
        for _ in range(steps(p["settle"])):
            mujoco.mj_step(m, d)
        out["closed_width"] = float(self.width())
        if self.width() <= self.gripper["min_opening"] + p["empty_width"]:
            out["failure"] = "empty_jaws"
            return out
        ref = self.com()
        for name in PULLS:
            axis, sign = PULL_AXES[name]
            d.xfrc_applied[self.obj, :] = 0.0
            d.xfrc_applied[self.obj, axis] = sign * p["pull_force"]
            max_d = 0.0
            for _ in range(steps(p["pull_duration"])):
                mujoco.mj_step(m, d)
                dist = float(np.linalg.norm(self.com() - ref))
                if not math.isfinite(dist):
                    dist = math.inf
                max_d = max(max_d, dist)
            held = max_d <= p["threshold"]
            out["pulls"].append({"direction": name, "max_displacement": max_d, "held": held})
            if not held:
                out["failure"] = out["failure"] or f"slipped {name}"
                if p["stop_at_first_failure"]:
                    break
        d.xfrc_applied[self.obj, :] = 0.0
        return out


# ----------------------------------------------------------------------------- driver

def dataset_files(folder):
    return sorted(
        os.path.join(folder, f)
        for f in os.listdir(folder)
        if f.endswith(".json") and f not in ("manifest.json", "inputs.json")
    )


def check_object(job):
    path, export, proto = job
    with open(path) as fh:
        data = json.load(fh)
    rec = data["object"]
    oid = rec["id"]
    kind = (rec.get("spec") or {}).get("kind", "mesh")
    grasps = data.get("grasps", [])
    if not grasps:
        return {"id": oid, "kind": kind, "grasps": []}
    with open(os.path.join(export, f"gripper_{data['gripper']}.json")) as fh:
        gripper = json.load(fh)
    mesh_path = os.path.join(export, "meshes", f"{oid}.obj")
    exact = None if proto["force_coacd"] else exported_parts(os.path.join(export, "parts", f"{oid}.json"))
    if exact is not None:
        parts, method = exact
    else:
        os.makedirs(os.path.join(export, "mujoco_parts"), exist_ok=True)
        parts, method = convex_parts(mesh_path, os.path.join(export, "mujoco_parts", f"{oid}.npz"))
    com, inertia = mass_properties(mesh_path, rec["mass"])
    sim = HoldSim(parts, com, inertia, rec["mass"], gripper, proto)
    rapier = None
    rpath = os.path.join(export, "rapier", f"{oid}.json")
    if os.path.exists(rpath):
        with open(rpath) as fh:
            rapier = json.load(fh)["results"]
    t0 = time.time()
    rows = []
    for i, g in enumerate(grasps):
        r = sim.run(np.asarray(g["pose"], dtype=float))
        row = {
            "index": i,
            "label": bool(g["hold"] if g.get("hold") is not None else g["success"]),
            "mujoco": r["failure"] is None,
            "mujoco_failure": r["failure"],
            "mujoco_pulls": [round(x["max_displacement"], 5) for x in r["pulls"]],
            "mujoco_width": r["closed_width"],
        }
        if rapier is not None:
            row["rapier_failure"] = describe_rapier(rapier[i])
        rows.append(row)
    return {
        "id": oid,
        "kind": kind,
        "convex": method,
        "com_error": float(np.linalg.norm(com - np.asarray(rec["center_of_mass"]))),
        "seconds": time.time() - t0,
        "grasps": rows,
    }


def describe_rapier(r):
    if r is None or "error" in r:
        return "error"
    f = r.get("failure")
    if f is None:
        return None
    if f["kind"] == "slipped":
        names = {"pos_x": "+x", "neg_x": "-x", "pos_y": "+y", "neg_y": "-y", "pos_z": "+z", "neg_z": "-z"}
        return f"slipped {names.get(f['direction'], f['direction'])}"
    return f["kind"]


def kappa(pairs):
    n = len(pairs)
    if n == 0:
        return float("nan"), float("nan")
    agree = sum(a == b for a, b in pairs) / n
    pa = sum(a for a, _ in pairs) / n
    pb = sum(b for _, b in pairs) / n
    pe = pa * pb + (1 - pa) * (1 - pb)
    k = (agree - pe) / (1 - pe) if pe < 1 else float("nan")
    return agree, k


def summarise(objects):
    by_kind = {}
    for o in objects:
        for g in o["grasps"]:
            by_kind.setdefault(o["kind"], []).append((g["label"], g["mujoco"]))
    rows = []
    allp = [p for v in by_kind.values() for p in v]
    for kind in sorted(by_kind) + ["all"]:
        pairs = allp if kind == "all" else by_kind[kind]
        agree, k = kappa(pairs)
        rows.append({
            "kind": kind,
            "objects": len({o["id"] for o in objects
                            if o["grasps"] and (kind == "all" or o["kind"] == kind)}),
            "grasps": len(pairs),
            "rapier_hold": sum(a for a, _ in pairs),
            "mujoco_hold": sum(b for _, b in pairs),
            "rapier_only": sum(a and not b for a, b in pairs),
            "mujoco_only": sum(b and not a for a, b in pairs),
            "agreement": agree,
            "kappa": k,
        })
    return rows


def print_table(rows, file=sys.stdout):
    print("| kind | objects | grasps | rapier holds | MuJoCo holds | only rapier | only MuJoCo "
          "| agreement | κ |", file=file)
    print("|---|---|---|---|---|---|---|---|---|", file=file)
    for r in rows:
        print(f"| {r['kind']} | {r['objects']} | {r['grasps']} | {r['rapier_hold']} | "
              f"{r['mujoco_hold']} | {r['rapier_only']} | {r['mujoco_only']} | "
              f"{100 * r['agreement']:.1f} % | {r['kappa']:.3f} |", file=file)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dataset", help="dataset folder written by `steer2grasp data` (its .json files)")
    ap.add_argument("export", help="folder written by the export_hold_check example")
    ap.add_argument("--out", default="mujoco_hold.json", help="per-grasp verdicts and the summary")
    ap.add_argument("--objects", type=int, default=0, help="only the first N objects (0: all)")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes (one object each)")
    ap.add_argument("--mu", type=float, default=0.8, help="Coulomb friction coefficient")
    ap.add_argument("--patch-radius", type=float, default=0.005, help="pad patch radius a (m)")
    ap.add_argument("--no-torsion", action="store_true", help="condim 3: no torsional friction")
    ap.add_argument("--timestep", type=float, default=0.0005, help="MuJoCo time step (s)")
    ap.add_argument(
        "--coacd",
        action="store_true",
        help="ignore the exported exact parts: hull or CoACD decomposition (the previous path)",
    )
    a = ap.parse_args()
    proto = protocol_from_args(a)
    files = dataset_files(a.dataset)
    if a.objects > 0:
        files = files[: a.objects]
    jobs = [(f, a.export, proto) for f in files]
    t0 = time.time()
    objects = []
    if a.jobs > 1:
        with mp.Pool(a.jobs) as pool:
            for o in pool.imap(check_object, jobs):
                objects.append(o)
                log(o)
    else:
        for j in jobs:
            o = check_object(j)
            objects.append(o)
            log(o)
    rows = summarise(objects)
    with open(a.out, "w") as fh:
        json.dump({"protocol": proto, "summary": rows, "objects": objects}, fh, indent=1)
    print_table(rows)
    print(f"{len(files)} objects in {time.time() - t0:.0f} s; verdicts in {a.out}")


def log(o):
    n = len(o["grasps"])
    agree = sum(g["label"] == g["mujoco"] for g in o["grasps"])
    print(f"{o['id']} {o['kind']} {o.get('convex', '-')}: {agree}/{n} agree", file=sys.stderr, flush=True)


if __name__ == "__main__":
    main()
