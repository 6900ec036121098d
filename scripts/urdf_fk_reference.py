#!/usr/bin/env python3
"""Reference tip poses for celldesign's URDF chain FK (src/kinematics/chain.rs, issue 21).

Writes tests/data/robots/urdf_fk_rtb.csv: for each test robot of tests/data/robots/
(ur10.urdf, kr6_r700.urdf, offset_wrist.urdf), 100 seeded random joint configurations
(uniform in +-2 pi) and the pose of link `tool0` in `base_link` that Peter Corke's
Robotics Toolbox for Python computes from the URDF file with its own URDF loader
(`Robot.URDF`, `fkine(q, end="tool0")`). Columns: robot, q1..q6 (rad), then the top three
rows of the 4x4 homogeneous transform, row-major (r11 r12 r13 px, r21 ...), m.

Usage: pip install roboticstoolbox-python
       python3 scripts/urdf_fk_reference.py
(roboticstoolbox-python 1.5.0, numpy 2.4.6 when the committed file was made.)
"""

import csv
import os
import warnings

import numpy as np
import roboticstoolbox as rtb
import xacrodoc.packages

HERE = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "tests", "data", "robots")
ROBOTS = ["ur10", "kr6_r700", "offset_wrist"]


def main():
    # The KR6's flange mesh is package://kr6_description/...; the package lives here.
    xacrodoc.packages.update_package_cache({"kr6_description": os.path.join(HERE, "kr6_description")})
    rng = np.random.default_rng(21)
    rows = []
    for name in ROBOTS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DeprecationWarning)
            robot = rtb.Robot.URDF(os.path.join(HERE, name + ".urdf"))
        assert robot.n == 6, (name, robot.n)
        for _ in range(100):
            q = rng.uniform(-2 * np.pi, 2 * np.pi, 6)
            t = robot.fkine(q, end="tool0").A
            rows.append([name] + list(q) + list(t[:3, :].reshape(-1)))
    header = ["robot", "q1", "q2", "q3", "q4", "q5", "q6"]
    header += ["r11", "r12", "r13", "px", "r21", "r22", "r23", "py", "r31", "r32", "r33", "pz"]
    with open(os.path.join(HERE, "urdf_fk_rtb.csv"), "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        for r in rows:
            w.writerow([r[0]] + ["%.17g" % v for v in r[1:]])
    print("wrote", len(rows), "rows")


if __name__ == "__main__":
    main()
