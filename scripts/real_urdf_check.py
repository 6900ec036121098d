#!/usr/bin/env python3
"""Independent check of celldesign on real ROS-Industrial URDFs (issue 21, "Done when").

The URDFs and meshes are not in the repository (vendor licences); they come from the
rtb-data package on PyPI (Robotics Toolbox's data: ROS-Industrial's ur_description and
kuka_experimental's kuka_kr6_support, with their collision STL meshes):

    pip download rtb-data==1.0.1 --no-deps && tar xzf rtb-data-1.0.1.tar.gz
    pip install roboticstoolbox-python xacrodoc
    cargo build --release
    python3 scripts/real_urdf_check.py --data rtb-data-1.0.1/rtbdata/xacro --work /tmp/real

For each arm (Universal Robots UR10 from ur_description's xacro; KUKA KR6 R900 sixx
from kuka_kr6_support's xacro, expanded by xacrodoc) it writes a cell around it and
measures the points below; for Robotics Toolbox's irb140.urdf (STL visual meshes) only
FK and the drawn visuals:

- FK: `celldesign fk --batch` (base_link → tool0) against Robotics Toolbox's own URDF
  loader (`Robot.URDF`, `fkine`) at 100 seeded random configurations within the URDF
  limits: the worst position error (m) and rotation error (Frobenius norm of the
  difference of the rotation matrices).
- IK completeness: for 20 seeded random reachable poses, Robotics Toolbox's numeric
  `ik_LM` from 200 random seeds each, within the URDF limits; every solution it finds
  must be one of `celldesign ik --batch`'s (joint by joint, modulo 2π, to 1e-6 rad).
- The workspace map's boundary STL (`celldesign workspace`): watertight when every
  edge, after welding equal vertices, is used by exactly two triangles in opposite
  directions.
- `celldesign verify` of the pick-and-place cell: its exit code (0 = passes) and the
  summary line.

Prints one block per arm; nothing is written to the repository.
"""

import argparse
import collections
import os
import re
import struct
import subprocess
import sys
import warnings

import numpy as np

REPO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")

# package name → directory under rtb-data's xacro folder.
PACKAGES = {
    "abb_irb140_support": "abb_irb140",
    "ur_description": "ur_description",
    "kuka_kr6_support": "kuka_description/kuka_kr6",
    "kuka_resources": "kuka_description/kuka_resources",
}

ROBOTS = [
    # name, xacro (relative to its package), cell edits (old, new) on cells/default.toml
    (
        "ur10",
        "ur_description/urdf/ur10_robot.urdf.xacro",
        [
            # ur_description's base_link is turned by pi about z from the DH frame 0:
            # the base turned back keeps the default cell's joint-space home and seeds.
            ("rpy_deg = [0.0, 0.0, 0.0]", "rpy_deg = [0.0, 0.0, 180.0]"),
            ("lower_deg = [", "# lower_deg = ["),
            ("upper_deg = [", "# upper_deg = ["),
            ("max_speed_deg_s = [", "# max_speed_deg_s = ["),
        ],
    ),
    (
        "kr6r900sixx",
        "kuka_kr6_support/urdf/kr6r900sixx.xacro",
        [
            # A 0.9 m arm: the default layout pulled in (bins 0.6 m out, the belt's stop
            # point 0.55 m), the base turned 45° so joint 1 (±170°) reaches every bin.
            ("rpy_deg = [0.0, 0.0, 0.0]", "rpy_deg = [0.0, 0.0, 45.0]"),
            ("lower_deg = [", "# lower_deg = ["),
            ("upper_deg = [", "# upper_deg = ["),
            ("max_speed_deg_s = [", "# max_speed_deg_s = ["),
            ("start = [0.0, -2.6]", "start = [0.0, -2.35]"),
            ("position = [0.0, -0.8, 1.2]", "position = [0.0, -0.55, 1.2]"),
            ("look_at = [0.0, -0.8, 0.345]", "look_at = [0.0, -0.55, 0.345]"),
            ("position = [0.0, -0.8, 1.25]", "position = [0.0, -0.55, 1.25]"),
            ("position = [-0.95, -0.8, 0.625]", "position = [-0.95, -0.55, 0.625]"),
            ("position = [0.95, -0.8, 0.625]", "position = [0.95, -0.55, 0.625]"),
            ("position = [0.9, 0.0, 0.0]", "position = [0.6, 0.0, 0.0]"),
            ("position = [0.0, 0.9, 0.0]", "position = [0.0, 0.6, 0.0]"),
            ("position = [-0.9, 0.0, 0.0]", "position = [-0.6, 0.0, 0.0]"),
            ("drop_height = 0.65", "drop_height = 0.5"),
            ("home_deg = [90.0, -90.0, 90.0, -90.0, -90.0, 0.0]", "home_deg = [0.0, -90.0, 90.0, 0.0, 90.0, 0.0]"),
            # Without a seed the shortest cycle is on B-U-N with joint 4 at 180°, 5° from
            # its ±185° limit: the joint-slack check fails. A pick seed on F-U-N.
            ("[vision]", "[targets.seeds_deg]\npick = [135.0, -67.36, 106.01, 0.0, 51.35, -90.0]\n\n[vision]"),
        ],
    ),
    # Robotics Toolbox's own irb140.urdf (a plain URDF with STL visual meshes; its wrist
    # axes 4 and 6 are 0.02 m apart, so no closed form): FK and the drawn visuals only.
    ("irb140", "abb_irb140_support/urdf/irb140.urdf", None),
]


def run(args, **kw):
    return subprocess.run(args, capture_output=True, text=True, **kw)


def expand(data, work):
    import xacrodoc
    import xacrodoc.packages

    pkgs = os.path.join(work, "pkgs")
    os.makedirs(pkgs, exist_ok=True)
    for name, rel in PACKAGES.items():
        link = os.path.join(pkgs, name)
        if not os.path.lexists(link):
            os.symlink(os.path.abspath(os.path.join(data, rel)), link)
    xacrodoc.packages.update_package_cache({n: os.path.join(pkgs, n) for n in PACKAGES})
    out = {}
    for name, xacro, _ in ROBOTS:
        if xacro.endswith(".urdf"):
            out[name] = os.path.join(pkgs, xacro)
            continue
        doc = xacrodoc.XacroDoc.from_file(os.path.join(pkgs, xacro), resolve_packages=False)
        path = os.path.join(work, name + ".urdf")
        doc.to_urdf_file(path, compare_existing=False)
        out[name] = path
    return pkgs, out


def write_cell(work, name, urdf, pkgs, edits):
    text = open(os.path.join(REPO, "cells", "default.toml")).read()
    text = text.replace(
        'model = "ur10"',
        'urdf = "%s"\npackage_dirs = ["%s"]\nbase_link = "base_link"\ntip_link = "tool0"' % (urdf, pkgs),
    )
    if name != "ur10":
        # The default cell's IK seeds are UR joint values.
        text = re.sub(r"\[targets\.seeds\]\n(?:\w+ = \[[^\]]*\]\n)*", "", text)
    for old, new in edits or []:
        assert old in text, (name, old)
        text = text.replace(old, new)
    path = os.path.join(work, name + ".toml")
    with open(path, "w") as fh:
        fh.write(text)
    return path


def rot_err(a, b):
    return float(np.linalg.norm(a[:3, :3] - b[:3, :3]))


def fk_check(bin_, cell, robot, rng, lo, hi, n=100):
    qs = rng.uniform(lo, hi, (n, 6))
    stdin = "\n".join(",".join("%.17g" % v for v in q) for q in qs)
    o = run([bin_, "fk", "--cell", cell, "--batch", "-", "--format", "csv"], input=stdin)
    assert o.returncode == 0, o.stderr
    rows = [l.split(",") for l in o.stdout.strip().splitlines()[1:]]
    worst_p = worst_r = 0.0
    for q, row in zip(qs, rows):
        m = np.array([float(v) for v in row[6:18]]).reshape(3, 4)
        t = robot.fkine(q, start="base_link", end="tool0").A
        worst_p = max(worst_p, float(np.linalg.norm(m[:, 3] - t[:3, 3])))
        worst_r = max(worst_r, float(np.linalg.norm(m[:, :3] - t[:3, :3])))
    return len(rows), worst_p, worst_r


def wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def ik_check(bin_, cell, robot, rng, lo, hi, poses=20, seeds=200):
    targets = [robot.fkine(rng.uniform(lo, hi), start="base_link", end="tool0").A for _ in range(poses)]
    stdin = "\n".join(",".join("%.17g" % v for v in t[:3, :].reshape(-1)) for t in targets)
    o = run([bin_, "ik", "--cell", cell, "--batch", "-", "--format", "csv"], input=stdin)
    assert o.returncode in (0, 1), o.stderr
    analytic = collections.defaultdict(list)
    for line in o.stdout.strip().splitlines()[1:]:
        f = line.split(",")
        analytic[int(f[0])].append(np.array([float(v) for v in f[2:8]]))
    numeric_total = missed = 0
    worst_numeric_err = 0.0
    for k, t in enumerate(targets):
        found = []
        for _ in range(seeds):
            q0 = rng.uniform(lo, hi)
            sol = robot.ik_LM(t, q0=q0, start="base_link", end="tool0", ilimit=100, slimit=1, tol=1e-14, joint_limits=True)
            q, ok = np.array(sol.q, dtype=float), bool(sol.success)
            if not ok:
                continue
            got = robot.fkine(q, start="base_link", end="tool0").A
            err = max(float(np.linalg.norm(got[:3, 3] - t[:3, 3])), rot_err(got, t))
            if err > 1e-9:
                continue
            if not any(np.all(np.abs(wrap(q - f)) < 1e-6) for f in found):
                found.append(q)
                worst_numeric_err = max(worst_numeric_err, err)
        rows = analytic.get(k, [])
        for q in found:
            numeric_total += 1
            if not any(np.all(np.abs(wrap(q - a)) < 1e-6) for a in rows):
                missed += 1
    analytic_total = sum(len(v) for v in analytic.values())
    return poses, numeric_total, missed, analytic_total


def watertight(path):
    data = open(path, "rb").read()
    n = struct.unpack("<I", data[80:84])[0]
    assert len(data) == 84 + 50 * n, "not a binary STL"
    index = {}
    edges = collections.Counter()
    for t in range(n):
        base = 84 + 50 * t + 12
        vs = []
        for k in range(3):
            v = data[base + 12 * k : base + 12 * k + 12]
            vs.append(index.setdefault(v, len(index)))
        for a, b in ((vs[0], vs[1]), (vs[1], vs[2]), (vs[2], vs[0])):
            edges[(a, b)] += 1
    bad = sum(1 for (a, b), c in edges.items() if c != 1 or edges.get((b, a), 0) != 1)
    return n, len(index), bad


def visual_nodes(glb):
    import json

    data = open(glb, "rb").read()
    n = struct.unpack("<I", data[12:16])[0]
    doc = json.loads(data[20 : 20 + n])
    return sum(1 for node in doc["nodes"] if node.get("name", "").startswith("visual/"))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--data", required=True, help="rtb-data's rtbdata/xacro directory")
    ap.add_argument("--work", required=True, help="a scratch directory (outside the repository)")
    ap.add_argument("--celldesign", default=os.path.join(REPO, "target", "release", "celldesign"))
    ap.add_argument("--no-verify", action="store_true")
    a = ap.parse_args()
    import roboticstoolbox as rtb

    os.makedirs(a.work, exist_ok=True)
    pkgs, urdfs = expand(a.data, a.work)
    for name, _, edits in ROBOTS:
        rng = np.random.default_rng(21)
        cell = write_cell(a.work, name, urdfs[name], pkgs, edits)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            robot = rtb.Robot.URDF(urdfs[name])
        lo, hi = robot.qlim[0], robot.qlim[1]
        print("==", name, urdfs[name])
        o = run([a.celldesign, "check", cell])
        print("check exit %d: %s" % (o.returncode, [l.strip() for l in o.stdout.splitlines() if l.strip().startswith("ik")]))
        n, wp, wr = fk_check(a.celldesign, cell, robot, rng, lo, hi)
        print("fk: %d configurations, worst position error %.3e m, rotation error %.3e" % (n, wp, wr))
        if edits is None:
            glb = os.path.join(a.work, name + ".glb")
            o = run([a.celldesign, "view", "--cell", cell, "--out", glb])
            notes = [l for l in o.stdout.splitlines() if l.startswith("note:")]
            print("view exit %d, %d notes, %d visual nodes" % (o.returncode, len(notes), visual_nodes(glb)))
            continue
        poses, numeric, missed, analytic = ik_check(a.celldesign, cell, robot, rng, lo, hi)
        print(
            "ik: %d poses, numeric (200 seeds each) found %d distinct solutions, %d not in celldesign's %d"
            % (poses, numeric, missed, analytic)
        )
        stl = os.path.join(a.work, name + "-workspace.stl")
        o = run([a.celldesign, "workspace", "--cell", cell, "--out", stl, "--resolution", "0.1", "--quiet"])
        if o.returncode != 0:
            print("workspace exit %d: %s" % (o.returncode, o.stderr.strip()[-300:]))
        else:
            tris, verts, bad = watertight(stl)
            print("workspace STL: %d triangles, %d vertices, %d edges not shared by exactly two opposite triangles" % (tris, verts, bad))
        glb = os.path.join(a.work, name + ".glb")
        o = run([a.celldesign, "view", "--cell", cell, "--out", glb])
        notes = [l for l in o.stdout.splitlines() if l.startswith("note:")]
        print(
            "view exit %d, %d visual nodes, %d notes%s"
            % (o.returncode, visual_nodes(glb), len(notes), (", the first: " + notes[0]) if notes else "")
        )
        if not a.no_verify:
            o = run([a.celldesign, "verify", cell])
            last = [l for l in o.stdout.splitlines() if l.strip()][-3:]
            print("verify exit %d: %s" % (o.returncode, " | ".join(s.strip() for s in last)))
            if o.returncode == 2:
                print(o.stderr.strip()[-500:])
        sys.stdout.flush()


if __name__ == "__main__":
    main()
