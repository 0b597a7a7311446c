#!/usr/bin/env python3
"""One-off import of the shipped robots' collision meshes from robosuite's MJCF models.

Reads robosuite's Panda, UR5e, Franka Hand and Robotiq 2F-85 collision meshes, poses them with
MuJoCo, derives each mesh's transform into the *project's* link frames (grasp-plugin/robots/
panda.urdf, ur5e.urdf, and the gripper frame of grasp-core's robot/gripper.rs), checks that the
transform is constant across random joint configurations, and writes binary STL files in those
frames to grasp-plugin/robots/meshes/. See tools/robot_meshes/README.md.

    python3 tools/robot_meshes/import_meshes.py --robosuite DIR --out grasp-plugin/robots/meshes

DIR is an unpacked robosuite 1.5.2 wheel (the folder holding robosuite/models/assets).
"""
import argparse
import json
import os
import re
import struct
import sys
import tempfile
import xml.etree.ElementTree as ET

import numpy as np

try:
    import mujoco
except ImportError:  # pragma: no cover
    sys.exit("needs the mujoco package: pip install mujoco")
from scipy.spatial import ConvexHull, cKDTree

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))
ROBOTS = os.path.join(REPO, "grasp-plugin", "robots")


# ---------------------------------------------------------------- small geometry helpers
def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def hom(r, t):
    m = np.eye(4)
    m[:3, :3] = r
    m[:3, 3] = t
    return m


def quat_to_rot(q):
    w, x, y, z = np.asarray(q, float) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def apply(m, v):
    return v @ m[:3, :3].T + m[:3, 3]


def read_stl(path):
    """Triangles (n, 3, 3) of a binary or ASCII STL file, float64."""
    data = open(path, "rb").read()
    if data[:5] == b"solid" and b"facet" in data[:400]:
        vs = [
            list(map(float, l.split()[1:4]))
            for l in data.decode().splitlines()
            if l.strip().startswith("vertex")
        ]
        return np.array(vs, float).reshape(-1, 3, 3)
    n = struct.unpack("<I", data[80:84])[0]
    rec = np.dtype([("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    return np.frombuffer(data[84 : 84 + 50 * n], dtype=rec)["v"].astype(np.float64)


def write_stl(path, tris, header):
    tris = np.asarray(tris, float)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(header.encode()[:80].ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            n = np.cross(t[1] - t[0], t[2] - t[0])
            ln = np.linalg.norm(n)
            n = n / ln if ln > 0 else n
            f.write(struct.pack("<3f", *n))
            f.write(struct.pack("<9f", *t.reshape(-1)))
            f.write(b"\0\0")


def convex_hull_tris(points):
    """Outward-oriented triangles of the convex hull of `points` (contains every point)."""
    h = ConvexHull(points)
    c = points[h.vertices].mean(0)
    out = []
    for s in h.simplices:
        t = points[s]
        if np.dot(np.cross(t[1] - t[0], t[2] - t[0]), t[0] - c) < 0:
            t = t[[0, 2, 1]]
        out.append(t)
    return np.array(out)


def volume(tris):
    return np.einsum("ij,ij->i", tris[:, 0], np.cross(tris[:, 1], tris[:, 2])).sum() / 6.0


# ---------------------------------------------------------------- the project's URDF FK
class UrdfChain:
    """Forward kinematics of a project URDF (revolute/prismatic about/along local axis)."""

    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.joints = {}
        for j in root.findall("joint"):
            o = j.find("origin")
            xyz = [float(x) for x in o.get("xyz", "0 0 0").split()] if o is not None else [0, 0, 0]
            rpy = [float(x) for x in o.get("rpy", "0 0 0").split()] if o is not None else [0, 0, 0]
            ax = j.find("axis")
            axis = [float(x) for x in ax.get("xyz").split()] if ax is not None else [0, 0, 1]
            r = rot_z(rpy[2]) @ rot_y(rpy[1]) @ rot_x(rpy[0])
            self.joints[j.find("child").get("link")] = dict(
                name=j.get("name"),
                parent=j.find("parent").get("link"),
                origin=hom(r, xyz),
                axis=np.array(axis, float),
                kind=j.get("type"),
            )

    def pose(self, link, q):
        """World pose of `link`; `q` maps joint name -> value."""
        if link not in self.joints:
            return np.eye(4)
        j = self.joints[link]
        parent = self.pose(j["parent"], q)
        v = q.get(j["name"], 0.0)
        if j["kind"] in ("revolute", "continuous"):
            a = j["axis"] / np.linalg.norm(j["axis"])
            k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
            m = hom(np.eye(3) + np.sin(v) * k + (1 - np.cos(v)) * k @ k, [0, 0, 0])
        elif j["kind"] == "prismatic":
            m = hom(np.eye(3), j["axis"] * v)
        else:
            m = np.eye(4)
        return parent @ j["origin"] @ m


# ---------------------------------------------------------------- MJCF helpers
def body_pose(model, data, name):
    b = model.body(name).id
    return hom(data.xmat[b].reshape(3, 3), data.xpos[b])


def collision_geoms(xml_path, body_name):
    """(mesh file, scale, pose in body) of the body's collision mesh geoms, from the XML text."""
    root = ET.parse(xml_path).getroot()
    meshes = {}
    for m in root.iter("mesh"):
        if m.get("file") and "_vis" not in m.get("file"):
            scale = [float(x) for x in m.get("scale", "1 1 1").split()]
            meshes.setdefault(m.get("name"), (m.get("file"), scale))
    out = []
    for b in root.iter("body"):
        if b.get("name") != body_name:
            continue
        for g in b.findall("geom"):
            if g.get("type") != "mesh" or g.get("contype") == "0" or g.get("group") == "1":
                continue
            file, scale = meshes[g.get("mesh")]
            pos = [float(x) for x in g.get("pos", "0 0 0").split()]
            quat = [float(x) for x in g.get("quat", "1 0 0 0").split()]
            out.append((os.path.join(os.path.dirname(xml_path), file), scale, hom(quat_to_rot(quat), pos)))
    return out


def mesh_in_body(geom):
    file, scale, pose = geom
    tris = read_stl(file) * np.array(scale)
    return apply(pose, tris.reshape(-1, 3)).reshape(-1, 3, 3)


def check_against_mujoco(model, data, xml_path, body):
    """Largest distance between our posing of the body's collision meshes and MuJoCo's."""
    bp = body_pose(model, data, body)
    worst = 0.0
    for gi in range(model.ngeom):
        if model.geom_bodyid[gi] != model.body(body).id or model.geom_type[gi] != mujoco.mjtGeom.mjGEOM_MESH:
            continue
        if model.geom_contype[gi] == 0 and model.geom_conaffinity[gi] == 0:
            continue
        mid = model.geom_dataid[gi]
        v = model.mesh_vert[model.mesh_vertadr[mid] : model.mesh_vertadr[mid] + model.mesh_vertnum[mid]]
        world_mj = v @ data.geom_xmat[gi].reshape(3, 3).T + data.geom_xpos[gi]
        ours = np.concatenate([apply(bp, mesh_in_body(g).reshape(-1, 3)) for g in collision_geoms(xml_path, body)])
        d, _ = cKDTree(ours).query(world_mj)
        worst = max(worst, float(d.max()))
    return worst


# ---------------------------------------------------------------- arms
# (our link, robosuite body, robosuite joint, our joint). The robosuite joint drives the body.
PANDA = dict(
    urdf="panda.urdf",
    xml="robots/panda/robot.xml",
    edits=[],
    links=[
        ("panda_link0", "link0", None, None),
        ("panda_link1", "link1", "joint1", "panda_joint1"),
        ("panda_link2", "link2", "joint2", "panda_joint2"),
        ("panda_link3", "link3", "joint3", "panda_joint3"),
        ("panda_link4", "link4", "joint4", "panda_joint4"),
        ("panda_link5", "link5", "joint5", "panda_joint5"),
        ("panda_link6", "link6", "joint6", "panda_joint6"),
        ("panda_link7", "link7", "joint7", "panda_joint7"),
    ],
    files=["link0", "link1", "link2", "link3", "link4", "link5", "link6", "link7"],
)
# robosuite's UR5e MJCF uses the rounded kinematics of ROS-Industrial's ur_e_description
# (d1 0.163, a3 0.392, d4 = 0.138 - 0.131 + 0.127, d5 0.1, d6 0.098). The bodies are moved to
# UR's published UR5e values (the meshes stay fixed in their own body frames, as in robosuite),
# so that the mesh-to-link transforms are exactly constant. robosuite's base frame is ROS's
# base_link (at q = 0 its tool sits at (+0.817, +0.232, 0.063)); ours is UR's DH base, base_link
# turned by pi about Z, so the MJCF base body is turned by pi: then the joint zeros agree.
UR5E = dict(
    urdf="ur5e.urdf",
    xml="robots/ur5e/robot.xml",
    edits=[
        ('<body name="base" pos="0 0 0">', '<body name="base" pos="0 0 0" quat="0 0 0 1">'),
        ('name="shoulder_link" pos="0 0 0.163"', 'name="shoulder_link" pos="0 0 0.1625"'),
        ('name="wrist_1_link" pos="0 0 0.392"', 'name="wrist_1_link" pos="0 0 0.3922"'),
        ('name="wrist_2_link" pos="0 0.127 0"', 'name="wrist_2_link" pos="0 0.1263 0"'),
        ('name="wrist_3_link" pos="0 0 0.1"', 'name="wrist_3_link" pos="0 0 0.0997"'),
        ('name="right_hand" pos="0 0.098 0"', 'name="right_hand" pos="0 0.0996 0"'),
    ],
    links=[
        ("base", "fixed_base_link", None, None),
        ("shoulder_link", "shoulder_link", "shoulder_pan_joint", "shoulder_pan_joint"),
        ("upper_arm_link", "upper_arm_link", "shoulder_lift_joint", "shoulder_lift_joint"),
        ("forearm_link", "forearm_link", "elbow_joint", "elbow_joint"),
        ("wrist_1_link", "wrist_1_link", "wrist_1_joint", "wrist_1_joint"),
        ("wrist_2_link", "wrist_2_link", "wrist_2_joint", "wrist_2_joint"),
        ("wrist_3_link", "wrist_3_link", "wrist_3_joint", "wrist_3_joint"),
    ],
    files=["base", "shoulder", "upperarm", "forearm", "wrist1", "wrist2", "wrist3"],
)

CANDIDATE_MAPS = [(s, o) for s in (1.0, -1.0) for o in (0.0, np.pi / 2, np.pi, -np.pi / 2)]


def load_edited(assets, spec):
    path = os.path.join(assets, spec["xml"])
    text = open(path).read()
    for old, new in spec["edits"]:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    # Write beside the original so that relative mesh paths resolve.
    fd, tmp = tempfile.mkstemp(suffix=".xml", dir=os.path.dirname(path))
    os.write(fd, text.encode())
    os.close(fd)
    return tmp


def import_arm(assets, spec, out_dir, rng, report):
    chain = UrdfChain(os.path.join(ROBOTS, spec["urdf"]))
    xml = load_edited(assets, spec)
    try:
        model = mujoco.MjModel.from_xml_path(xml)
        data = mujoco.MjData(model)
        limits = {
            model.joint(i).name: model.jnt_range[i] for i in range(model.njnt)
        }
        maps = {}  # robosuite joint -> (sign, offset): q_mj = sign * q_ours + offset
        configs = [rng.uniform(-2.5, 2.5, size=len(spec["links"])) for _ in range(12)]

        def set_q(qs, upto):
            data.qpos[:] = 0
            q_ours = {}
            for k, (_, _, jm, jo) in enumerate(spec["links"][: upto + 1]):
                if jm is None:
                    continue
                lo, hi = limits[jo] if jo in limits else limits[jm]
                v = np.clip(qs[k], max(lo, -2.5), min(hi, 2.5))
                q_ours[jo] = v
                s, o = maps.get(jm, (1.0, 0.0))
                data.qpos[model.joint(jm).qposadr[0]] = s * v + o
            mujoco.mj_kinematics(model, data)
            return q_ours

        def transforms(k):
            ts = []
            for qs in configs:
                q_ours = set_q(qs, k)
                ours = chain.pose(spec["links"][k][0], q_ours)
                ts.append(np.linalg.inv(ours) @ body_pose(model, data, spec["links"][k][1]))
            return ts

        def constant(k):
            ts = transforms(k)
            return max(np.abs(t - ts[0]).max() for t in ts) < 1e-9

        def search(k):
            """Depth-first search over the joints' (sign, offset) maps, identity first. A
            constant offset about a joint's own axis keeps its own link's transform constant
            and shows only in the next link, so a joint's map is confirmed one link later."""
            if k == len(spec["links"]):
                return True
            jm = spec["links"][k][2]
            for cand in CANDIDATE_MAPS if jm is not None else [None]:
                if jm is not None:
                    maps[jm] = cand
                if constant(k) and (k == 0 or constant(k - 1)) and search(k + 1):
                    return True
            return False

        assert search(0), f"no joint maps make {spec['urdf']}'s mesh transforms constant"
        result = {}
        for k, (link, body, jm, jo) in enumerate(spec["links"]):
            ts = transforms(k)
            spread = max(np.abs(t - ts[0]).max() for t in ts)
            # Our posing of the meshes agrees with MuJoCo's own (checks the XML reading).
            set_q(configs[0], k)
            mj_err = check_against_mujoco(model, data, xml, body)
            t = ts[0]
            tris = np.concatenate([mesh_in_body(g) for g in collision_geoms(xml, body)])
            tris = apply(t, tris.reshape(-1, 3)).reshape(-1, 3, 3)
            result[link] = (tris, spread, mj_err, maps.get(jm))
            report.append(
                f"{spec['urdf']}: {link} <- robosuite body {body}: transform spread over 12 random q "
                f"{spread:.1e}, posing vs MuJoCo {mj_err:.1e} m, joint map {maps.get(jm)}"
            )
            assert spread < 1e-9, (link, spread)
            assert mj_err < 1e-6, (link, mj_err)
        return result
    finally:
        os.unlink(xml)


# ---------------------------------------------------------------- grippers
def box_tris(center, half, pose=np.eye(4)):
    """12 outward triangles of a box (centre, half extents) placed by `pose`."""
    c = np.array(center, float)
    h = np.array(half, float)
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * h + c
    tris = convex_hull_tris(corners)
    return apply(pose, tris.reshape(-1, 3)).reshape(-1, 3, 3)


def prism_tris(radius, z0, z1, sides=24):
    """A right prism whose polygon circumscribes the circle of `radius` (so it contains the
    cylinder), from z0 to z1."""
    rr = radius / np.cos(np.pi / sides)
    ring = [(rr * np.cos(2 * np.pi * (k + 0.5) / sides), rr * np.sin(2 * np.pi * (k + 0.5) / sides)) for k in range(sides)]
    pts = np.array([[x, y, z] for z in (z0, z1) for x, y in ring])
    return convex_hull_tris(pts)


def import_franka_hand(assets, report):
    """Franka Hand meshes in the gripper frame G = flange * Rz(pi/4) (see gripper.rs).

    Placement as in Franka's franka_description (and our panda.urdf): the hand mesh is fixed in
    panda_hand = flange * Rz(-pi/4); the left finger's frame is panda_hand * (0, 0, 0.0584),
    moving along the hand's +Y; the right finger is the left one turned by pi about Z, moving -Y.
    (robosuite's MJCF puts the fingers at z = 0.0524; we keep Franka's 0.0584.)
    """
    g_from_hand = hom(rot_z(-np.pi / 2), [0, 0, 0])
    d = os.path.join(assets, "grippers", "meshes", "panda_gripper")
    hand = apply(g_from_hand, read_stl(os.path.join(d, "hand.stl")).reshape(-1, 3)).reshape(-1, 3, 3)
    finger = read_stl(os.path.join(d, "finger.stl")) + np.array([0, 0, 0.0584])
    finger = apply(g_from_hand, finger.reshape(-1, 3)).reshape(-1, 3, 3)
    for name, t in (("hand", hand), ("finger (left, opening 0)", finger)):
        v = t.reshape(-1, 3)
        report.append(f"franka_hand {name}: gripper-frame bounds {np.round(v.min(0), 4)} .. {np.round(v.max(0), 4)}")
    return hand, finger


RQ_JOINTS = [
    ("finger_joint", 1.0),
    ("left_inner_knuckle_joint", 1.0),
    ("left_inner_finger_joint", -1.0),
    ("right_outer_knuckle_joint", 1.0),
    ("right_inner_knuckle_joint", 1.0),
    ("right_inner_finger_joint", -1.0),
]
RQ_MOVING = ["left_outer_knuckle", "left_inner_finger", "left_inner_knuckle",
             "right_outer_knuckle", "right_inner_finger", "right_inner_knuckle"]
# Coupling between the UR flange and the 2F-85 base, as in MuJoCo Menagerie's robotiq_2f85
# (base_mount at 0.007 plus base at 0.0038 above it): the base link sits 0.0108 m above the flange.
RQ_COUPLING = 0.0108
RQ_COUPLING_RADIUS = 0.0375  # robosuite's robotiq_gripper_coupling mesh: 75 mm diameter


def import_robotiq(assets, report, thetas):
    # robosuite declares the base mesh name twice, the second time for a visual file it does not
    # ship; a copy without that declaration loads in plain MuJoCo.
    xml = load_edited(assets, dict(xml="grippers/robotiq_gripper_85.xml", edits=[(
        '<mesh name="robotiq_arg2f_base_link" file="meshes/robotiq_85_gripper/robotiq_arg2f_base_link_vis.stl" />',
        '')]))
    try:
        return _import_robotiq(xml, report, thetas)
    finally:
        os.unlink(xml)


def _import_robotiq(xml, report, thetas):
    model = mujoco.MjModel.from_xml_path(xml)
    data = mujoco.MjData(model)
    # G from the adapter frame: closing axis (adapter Y) -> G X, lifted by the coupling.
    g_from_a = hom(rot_z(-np.pi / 2), [0, 0, RQ_COUPLING])

    def body_tris(body, with_boxes):
        bp = body_pose(model, data, body)
        tris = [mesh_in_body(g) for g in collision_geoms(xml, body)]
        if with_boxes:
            root = ET.parse(xml).getroot()
            for b in root.iter("body"):
                if b.get("name") == body:
                    for g in b.findall("geom"):
                        if g.get("type") == "box" and g.get("contype") != "0":
                            tris.append(box_tris([float(x) for x in g.get("pos").split()],
                                                 [float(x) for x in g.get("size").split()]))
        t = np.concatenate(tris)
        return apply(g_from_a @ bp, t.reshape(-1, 3)).reshape(-1, 3, 3)

    def pose_at(theta):
        data.qpos[:] = 0
        for j, s in RQ_JOINTS:
            data.qpos[model.joint(j).qposadr[0]] = s * theta
        mujoco.mj_kinematics(model, data)

    pose_at(0.0)
    mj_err = check_against_mujoco(model, data, xml, "robotiq_85_adapter_link")
    base = body_tris("robotiq_85_adapter_link", False)
    coupling = prism_tris(RQ_COUPLING_RADIUS, 0.0, RQ_COUPLING)
    posed = []
    for th in thetas:
        pose_at(th)
        # Pad inner faces: the pad boxes' faces nearest the centre, along G X.
        faces = []
        for side in ("left", "right"):
            gid = model.geom(f"{side}_fingerpad_collision").id
            c = g_from_a @ hom(data.geom_xmat[gid].reshape(3, 3), data.geom_xpos[gid])
            corners = apply(c, np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * model.geom_size[gid])
            faces.append(corners)
        inner = min(abs(faces[0][:, 0]).min(), abs(faces[1][:, 0]).min())
        width = 2 * inner
        zs = np.concatenate([f[:, 2] for f in faces])
        tris = np.concatenate([body_tris(b, True) for b in RQ_MOVING])
        posed.append((th, width, tris, zs.min(), zs.max()))
        report.append(f"robotiq_2f85 theta {th:.3f}: opening {width * 1000:.1f} mm, pads z {zs.min():.4f}..{zs.max():.4f}, "
                      f"moving parts z {tris[..., 2].min():.4f}..{tris[..., 2].max():.4f}, |x| max {abs(tris[..., 0]).max():.4f}, |y| max {abs(tris[..., 1]).max():.4f}")
    report.append(f"robotiq_2f85 base posing vs MuJoCo {mj_err:.1e} m; base bounds {np.round(base.reshape(-1, 3).min(0), 4)} .. {np.round(base.reshape(-1, 3).max(0), 4)}")
    return base, coupling, posed


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robosuite", required=True, help="unpacked robosuite wheel (holds robosuite/models/assets)")
    ap.add_argument("--out", default=os.path.join(ROBOTS, "meshes"))
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--dry-run", action="store_true", help="check and report, write nothing")
    args = ap.parse_args()
    assets = os.path.join(args.robosuite, "robosuite", "models", "assets")
    rng = np.random.default_rng(args.seed)
    report = []
    out = {}
    for name, spec in (("panda", PANDA), ("ur5e", UR5E)):
        res = import_arm(assets, spec, args.out, rng, report)
        for (link, _, _, _), file in zip(spec["links"], spec["files"]):
            tris = res[link][0]
            hull = convex_hull_tris(tris.reshape(-1, 3))
            if len(tris) > 2000:
                # Too large to ship: keep its convex hull, which contains the original mesh.
                report.append(f"{name}/{file}.stl: {len(tris)} triangles, volume {volume(tris):.6f} m3 -> convex hull "
                              f"{len(hull)} triangles, volume {volume(hull):.6f} m3")
                tris = hull
            out[f"{name}/{file}.stl"] = (tris, f"steer2grasp {name} {link} collision mesh, {link} frame, m")
    hand, finger = import_franka_hand(assets, report)
    out["franka_hand/hand.stl"] = (hand, "steer2grasp Franka Hand collision mesh, gripper frame, m")
    out["franka_hand/finger.stl"] = (finger, "steer2grasp Franka Hand left finger at opening 0, gripper frame, m")
    thetas = [0.0, 0.2, 0.4, 0.6, 0.8]
    base, coupling, posed = import_robotiq(assets, report, thetas)
    out["robotiq_2f85/base.stl"] = (base, "steer2grasp Robotiq 2F-85 base collision mesh, gripper frame, m")
    out["robotiq_2f85/coupling.stl"] = (coupling, "steer2grasp 2F-85 coupling, 24-gon prism around r 37.5 mm, 10.8 mm")
    widths = {}
    for th, w, tris, _, _ in posed:
        key = f"robotiq_2f85/fingers_{int(round(w * 1000)):03d}mm.stl"
        out[key] = (tris, f"steer2grasp 2F-85 linkage+fingers, opening {w:.5f} m, gripper frame")
        widths[key] = w
    for line in report:
        print(line)
    total = sum(84 + 50 * len(t) for t, _ in out.values())
    print(f"{len(out)} files, {total / 1e6:.2f} MB")
    if not args.dry_run:
        for rel, (tris, header) in out.items():
            write_stl(os.path.join(args.out, rel), tris, header)
        with open(os.path.join(args.out, "robotiq_2f85", "openings.json"), "w") as f:
            json.dump({os.path.basename(k): round(v, 6) for k, v in widths.items()}, f, indent=1)
        with open(os.path.join(HERE, "import_report.txt"), "w") as f:
            f.write("\n".join(report) + "\n")


if __name__ == "__main__":
    main()
