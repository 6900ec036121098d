#!/usr/bin/env python3
"""Writes the test robots of tests/data/robots/ (issue 21) from published numbers.

- ur10.urdf: Universal Robots' UR10 (CB3) standard-DH table (UR support article
  "Parameters for calculations of kinematics and dynamics"; the numbers of
  src/model/robot.rs). Each joint origin is the previous DH row's Tz(d)·Tx(a)·Rx(alpha),
  every axis z, tool0 the DH flange frame: the file follows the DH frames exactly, so
  its FK is `celldesign fk`'s base_from_flange. (ROS-Industrial's ur_description turns
  the base by pi about z and uses other link frames; this file does not.) A fixed joint
  inside the upper arm and a fixed flange link test the folding.
- kr6_r700.urdf: the KUKA KR6 R700 sixx from its OPW parameters as ROS-Industrial's
  opw_kinematics lists them (makeKukaKR6_R700_sixx: c1 0.400, c2 0.315, c3 0.365,
  c4 0.080, a1 0.025, a2 -0.035, b 0; offsets [0, -pi/2, 0, 0, 0, 0]; signs
  [-1, 1, 1, -1, 1, -1]), laid out as ROS-Industrial's KUKA descriptions are: every link
  frame parallel to the base at q = 0, the arm stretched forward along +x, axis 1 -z,
  axes 4 and 6 -x, tool0 turned so its z axis points out of the flange. Simple box and
  cylinder collision shapes, one STL mesh found through package://, no inertials; joint
  ranges and speeds illustrative (near KUKA's data sheet, not checked against it).
  `<visual>` elements for `view`: a binary STL block on the base, the flange STL, a
  cylinder, a box and a sphere.
- cells/robots/abb_irb2400.urdf: the ABB IRB 2400/10 from its OPW parameters as
  opw_kinematics lists them (makeIrb2400_10, the one it tests against IKFast: c1 0.615,
  c2 0.705, c3 0.755, c4 0.085, a1 0.100, a2 -0.135, b 0), laid out as ROS-Industrial's
  ABB descriptions are (link frames parallel to the base at q = 0, upper arm up, forearm
  forward, axes z y y x y x, tool0 with z out of the flange). Joint ranges and speeds
  from ABB's IRB 2400 product specification (axis 1 ±180°, 2 −100…+110°, 3 −60…+65°,
  4 ±200°, 5 ±120°, 6 ±400°; 150, 150, 150, 360, 360, 450 °/s). Simple boxes and
  cylinders that enclose the arm's outline as drawn in the specification, rounded up;
  no inertials and no efforts (ABB publishes neither per link), so the torque check is
  skipped and the cell states the 10 kg rated payload.
- offset_wrist.urdf: the same arm with the wrist axes moved apart (axis 5 0.03 m from
  axis 4, axis 6 0.02 m from axis 5): no closed form, the numeric IK's case.

Usage: python3 scripts/robot_urdfs.py   (writes the files; needs only the standard library)
"""

import os
import struct
from math import pi

OUT = os.path.join(os.path.dirname(__file__), "..", "tests", "data", "robots")


def f(v):
    return repr(float(v))


def origin(xyz, rpy=(0, 0, 0)):
    return '<origin xyz="%s" rpy="%s"/>' % (" ".join(map(f, xyz)), " ".join(map(f, rpy)))


def link(name, collisions=(), inertial=None, visuals=()):
    body = []
    for v in visuals:
        body.append("    <visual>\n      %s\n      <geometry>%s</geometry>\n    </visual>" % v)
    for c in collisions:
        body.append("    <collision>\n      %s\n      <geometry>%s</geometry>\n    </collision>" % c)
    if inertial is not None:
        mass, com = inertial
        body.append(
            '    <inertial>\n      %s\n      <mass value="%s"/>\n'
            '      <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>\n'
            "    </inertial>" % (origin(com), f(mass))
        )
    if not body:
        return '  <link name="%s"/>' % name
    return '  <link name="%s">\n%s\n  </link>' % (name, "\n".join(body))


def joint(name, kind, parent, child, xyz, rpy=(0, 0, 0), axis=None, limit=None):
    lines = ['  <joint name="%s" type="%s">' % (name, kind)]
    lines.append('    <parent link="%s"/>' % parent)
    lines.append('    <child link="%s"/>' % child)
    lines.append("    " + origin(xyz, rpy))
    if axis is not None:
        lines.append('    <axis xyz="%s"/>' % " ".join(map(f, axis)))
    if limit is not None:
        lo, hi, vel, eff = limit
        lines.append(
            '    <limit lower="%s" upper="%s" velocity="%s" effort="%s"/>' % (f(lo), f(hi), f(vel), f(eff))
        )
    lines.append("  </joint>")
    return "\n".join(lines)


def cyl(r, l):
    return '<cylinder radius="%s" length="%s"/>' % (f(r), f(l))


def box(x, y, z):
    return '<box size="%s %s %s"/>' % (f(x), f(y), f(z))


def write(name, comment, robot, parts, out_dir=OUT):
    text = '<?xml version="1.0"?>\n<!-- %s -->\n<robot name="%s">\n%s\n</robot>\n' % (
        comment,
        robot,
        "\n".join(parts),
    )
    with open(os.path.join(out_dir, name), "w") as fh:
        fh.write(text)


def ur10():
    d1, a2, a3, d4, d5, d6 = 0.1273, -0.612, -0.5723, 0.163941, 0.1157, 0.0922
    masses = [7.1, 12.7, 4.27, 2.0, 2.0, 0.365]
    deg = pi / 180
    lim = lambda v: (-2 * pi, 2 * pi, v * deg, 0)
    speeds = [120, 120, 180, 180, 180, 180]
    names = ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link"]
    parts = [
        link("base_link", [(origin((0, 0, 0.05)), cyl(0.095, 0.1))]),
        link("base_link_inertia", inertial=(4.0, (0, 0, 0.05))),
        joint("base_link-base_link_inertia", "fixed", "base_link", "base_link_inertia", (0, 0, 0)),
        link(names[0], [(origin((0, 0, 0)), cyl(0.075, 0.2))], (masses[0], (0.021, 0, 0.027))),
        link(names[1], [(origin((-0.306, 0, 0.176), (0, pi / 2, 0)), cyl(0.06, 0.612))], (masses[1], (0.38, 0, 0.158))),
        link("upper_arm_mid"),
        link(names[2], [(origin((-0.286, 0, 0.049), (0, pi / 2, 0)), cyl(0.045, 0.5723))], (masses[2], (0.24, 0, 0.068))),
        link(names[3], [(origin((0, 0, 0)), cyl(0.046, 0.12))], (masses[3], (0, 0.007, 0.018))),
        link(names[4], [(origin((0, 0, 0)), cyl(0.046, 0.12))], (masses[4], (0, 0.007, 0.018))),
        link(names[5], [(origin((0, 0, -0.02)), cyl(0.046, 0.04))], (masses[5], (0, 0, -0.026))),
        link("flange"),
        link("tool0"),
        joint("shoulder_pan_joint", "revolute", "base_link", names[0], (0, 0, 0), axis=(0, 0, 1), limit=lim(speeds[0])),
        joint("shoulder_lift_joint", "revolute", names[0], names[1], (0, 0, d1), (pi / 2, 0, 0), (0, 0, 1), lim(speeds[1])),
        joint("upper_arm-mid", "fixed", names[1], "upper_arm_mid", (-0.3, 0, 0)),
        joint("elbow_joint", "revolute", "upper_arm_mid", names[2], (a2 + 0.3, 0, 0), axis=(0, 0, 1), limit=lim(speeds[2])),
        joint("wrist_1_joint", "revolute", names[2], names[3], (a3, 0, 0), axis=(0, 0, 1), limit=lim(speeds[3])),
        joint("wrist_2_joint", "revolute", names[3], names[4], (0, 0, d4), (pi / 2, 0, 0), (0, 0, 1), lim(speeds[4])),
        joint("wrist_3_joint", "revolute", names[4], names[5], (0, 0, d5), (-pi / 2, 0, 0), (0, 0, 1), lim(speeds[5])),
        joint("wrist_3-flange", "fixed", names[5], "flange", (0, 0, d6)),
        joint("flange-tool0", "fixed", "flange", "tool0", (0, 0, 0)),
    ]
    write(
        "ur10.urdf",
        "UR10 (CB3) on its standard-DH frames, written by scripts/robot_urdfs.py: FK equals "
        "celldesign's built-in ur10 (tool0 = the DH flange). Not ur_description's frames "
        "(that base is turned by pi about z).",
        "ur10_dh",
        parts,
    )


def kr6(offset_wrist):
    deg = pi / 180
    lims = [(-170, 170, 360), (-190, 45, 300), (-120, 156, 360), (-185, 185, 381), (-120, 120, 388), (-350, 350, 615)]
    lim = [(lo * deg, hi * deg, v * deg, 0) for lo, hi, v in lims]
    j5 = (0.365, 0, 0.03) if offset_wrist else (0.365, 0, 0)
    j6 = (0.08, 0, 0.02) if offset_wrist else (0.08, 0, 0)
    flange_geom = (
        '<mesh filename="package://kr6_description/meshes/flange.stl" scale="0.001 0.001 0.001"/>'
    )
    # Visuals (drawn by `view`, never checked) on the OPW arm only: a binary STL on the
    # base, the ASCII flange STL, and one of each primitive.
    vis = lambda *v: () if offset_wrist else v
    base_visual = (
        '<mesh filename="package://kr6_description/meshes/visual/base_link.stl" scale="0.001 0.001 0.001"/>'
    )
    parts = [
        link("base_link", [(origin((0, 0, 0.1)), cyl(0.1, 0.2))], visuals=vis((origin((0, 0, 0)), base_visual))),
        link("base"),
        joint("base_link-base", "fixed", "base_link", "base", (0, 0, 0)),
        link("link_1", [(origin((0, 0, 0.1)), cyl(0.09, 0.2))], visuals=vis((origin((0, 0, 0.1)), cyl(0.085, 0.2)))),
        link("link_2", [(origin((0.13, 0, 0)), box(0.34, 0.12, 0.12))], visuals=vis((origin((0.13, 0, 0)), box(0.33, 0.11, 0.11)))),
        link("link_3", [(origin((0.0, 0, 0.0175)), box(0.12, 0.12, 0.12))], visuals=vis((origin((0.0, 0, 0.0175)), '<sphere radius="0.06"/>'))),
        link("link_4", [(origin((0.18, 0, 0), (0, pi / 2, 0)), cyl(0.045, 0.3))]),
        link("link_5", [(origin((0, 0, 0), (pi / 2, 0, 0)), cyl(0.04, 0.09))]),
        link("link_6", [(origin((-0.005, 0, 0), (0, pi / 2, 0)), flange_geom)], visuals=vis((origin((-0.005, 0, 0), (0, pi / 2, 0)), flange_geom))),
        link("tool0"),
        joint("joint_a1", "revolute", "base_link", "link_1", (0, 0, 0.208), axis=(0, 0, -1), limit=lim[0]),
        joint("joint_a2", "revolute", "link_1", "link_2", (0.025, 0, 0.192), axis=(0, 1, 0), limit=lim[1]),
        joint("joint_a3", "revolute", "link_2", "link_3", (0.315, 0, 0), axis=(0, 1, 0), limit=lim[2]),
        joint("joint_a4", "revolute", "link_3", "link_4", (0, 0, 0.035), axis=(-1, 0, 0), limit=lim[3]),
        joint("joint_a5", "revolute", "link_4", "link_5", j5, axis=(0, 1, 0), limit=lim[4]),
        joint("joint_a6", "revolute", "link_5", "link_6", j6, axis=(-1, 0, 0), limit=lim[5]),
        joint("joint_a6-tool0", "fixed", "link_6", "tool0", (0, 0, 0), (0, pi / 2, 0)),
    ]
    if offset_wrist:
        name, robot = "offset_wrist.urdf", "offset_wrist_6r"
        comment = (
            "A KR6-like 6R arm whose wrist axes do not meet (axis 5 0.03 m from axis 4, axis 6 "
            "0.02 m from axis 5), written by scripts/robot_urdfs.py: no closed-form IK."
        )
    else:
        name, robot = "kr6_r700.urdf", "kuka_kr6r700sixx_opw"
        comment = (
            "KUKA KR6 R700 sixx from its published OPW parameters (opw_kinematics), written by "
            "scripts/robot_urdfs.py; simple collision shapes, no inertials; the joint ranges and "
            "speeds are illustrative (near KUKA's data sheet, not checked against it)."
        )
    write(name, comment, robot, parts)


def irb2400():
    deg = pi / 180
    lims = [(-180, 180, 150), (-100, 110, 150), (-60, 65, 150), (-200, 200, 360), (-120, 120, 360), (-400, 400, 450)]
    lim = [(lo * deg, hi * deg, v * deg, 0) for lo, hi, v in lims]
    parts = [
        link("base_link", [(origin((-0.05, 0, 0.2)), box(0.6, 0.5, 0.4))]),
        link("link_1", [
            (origin((0, 0, 0.48)), cyl(0.22, 0.16)),
            (origin((0.1, 0, 0.615), (pi / 2, 0, 0)), cyl(0.16, 0.42)),
        ]),
        link("link_2", [(origin((0, 0, 0.315)), box(0.18, 0.22, 0.81))]),
        link("link_3", [(origin((0, 0, 0.06)), box(0.24, 0.26, 0.32))]),
        link("link_4", [(origin((0.37, 0, 0), (0, pi / 2, 0)), cyl(0.07, 0.5))]),
        link("link_5", [(origin((0, 0, 0), (pi / 2, 0, 0)), cyl(0.065, 0.14)), (origin((0.04, 0, 0), (0, pi / 2, 0)), cyl(0.05, 0.08))]),
        link("link_6", [(origin((-0.01, 0, 0), (0, pi / 2, 0)), cyl(0.04, 0.02))]),
        link("tool0"),
        joint("joint_1", "revolute", "base_link", "link_1", (0, 0, 0), axis=(0, 0, 1), limit=lim[0]),
        joint("joint_2", "revolute", "link_1", "link_2", (0.1, 0, 0.615), axis=(0, 1, 0), limit=lim[1]),
        joint("joint_3", "revolute", "link_2", "link_3", (0, 0, 0.705), axis=(0, 1, 0), limit=lim[2]),
        joint("joint_4", "revolute", "link_3", "link_4", (0, 0, 0.135), axis=(1, 0, 0), limit=lim[3]),
        joint("joint_5", "revolute", "link_4", "link_5", (0.755, 0, 0), axis=(0, 1, 0), limit=lim[4]),
        joint("joint_6", "revolute", "link_5", "link_6", (0.085, 0, 0), axis=(1, 0, 0), limit=lim[5]),
        joint("joint_6-tool0", "fixed", "link_6", "tool0", (0, 0, 0), (0, pi / 2, 0)),
    ]
    out_dir = os.path.join(os.path.dirname(__file__), "..", "cells", "robots")
    os.makedirs(out_dir, exist_ok=True)
    write(
        "abb_irb2400.urdf",
        "ABB IRB 2400/10 from its published OPW parameters (opw_kinematics makeIrb2400_10), "
        "written by scripts/robot_urdfs.py: ROS-Industrial-style frames, simple collision "
        "shapes, joint ranges and speeds of ABB's product specification, no inertials.",
        "abb_irb2400",
        parts,
        out_dir,
    )


def flange_stl():
    # A square plate 0.1 m across and 0.01 m thick, in millimetres (scaled by 0.001 in the URDF).
    h, t = 50.0, 10.0
    v = [(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0), (-h, -h, t), (h, -h, t), (h, h, t), (-h, h, t)]
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    out = ["solid flange"]
    for a, b, c in faces:
        out.append("  facet normal 0 0 0\n    outer loop")
        for k in (a, b, c):
            out.append("      vertex %g %g %g" % v[k])
        out.append("    endloop\n  endfacet")
    out.append("endsolid flange\n")
    with open(os.path.join(OUT, "kr6_description", "meshes", "flange.stl"), "w") as fh:
        fh.write("\n".join(out))


def base_visual_stl():
    # A binary STL: the base's 0.2 m by 0.2 m by 0.2 m block, in millimetres (scaled by
    # 0.001 in the URDF), 12 triangles.
    h, t = 100.0, 200.0
    v = [(-h, -h, 0), (h, -h, 0), (h, h, 0), (-h, h, 0), (-h, -h, t), (h, -h, t), (h, h, t), (-h, h, t)]
    faces = [(0, 2, 1), (0, 3, 2), (4, 5, 6), (4, 6, 7), (0, 1, 5), (0, 5, 4), (1, 2, 6), (1, 6, 5), (2, 3, 7), (2, 7, 6), (3, 0, 4), (3, 4, 7)]
    out = bytearray(b"binary STL of the KR6 test arm's base visual".ljust(80, b" "))
    out += struct.pack("<I", len(faces))
    for face in faces:
        out += struct.pack("<3f", 0, 0, 0)
        for k in face:
            out += struct.pack("<3f", *v[k])
        out += b"\0\0"
    path = os.path.join(OUT, "kr6_description", "meshes", "visual", "base_link.stl")
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as fh:
        fh.write(out)


if __name__ == "__main__":
    os.makedirs(os.path.join(OUT, "kr6_description", "meshes"), exist_ok=True)
    ur10()
    kr6(False)
    kr6(True)
    irb2400()
    flange_stl()
    base_visual_stl()
