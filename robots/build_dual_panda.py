"""Generate robots/dual_panda.urdf: two Franka Pandas on a 4-DoF elastic mast.

Geometry (metres, kg, rad), thesis Sec. 3.7 / Table 3.1 small-scale system:

    world --fixed (0,0,0.30)--> pedestal_top
      base_j1 revolute x  at the pedestal top        -> base_link1  (0.49 kg)
      base_j2 revolute y  at (0,0,0.258) from j1     -> base_link2  (2.38 kg)
      base_j3 revolute x  at (0,0,0.098) from j2     -> base_link3  (0.49 kg)
      base_j4 revolute y  at (0,0,0.258) from j3     -> base_link4  (33.70 kg, torso)
    base_link4 --left_mount  (-0.25,0,0.14) yaw pi--> left_panda_link0
    base_link4 --right_mount ( 0.25,0,0.14) yaw 0 --> right_panda_link0
    <side>_panda_hand_tcp --fixed (0,0,0)--> <side>_tool

The two universal joints of the elastic (un-actuated) base are each modelled
as two revolute joints (x then y).  Their limits are +/-0.3 rad with effort 0;
their stiffness/damping live in dual_panda.yaml, not here.  Both arm bases sit
at z = 0.30+0.258+0.098+0.258+0.14 = 1.054 m; the left arm faces -x (toward
the support wall), the right arm faces +x.

Table 3.1 gives inertias in a link frame whose x axis runs along the link (up
the mast); the <inertial> origin rpy="0 -pi/2 0" maps that x axis onto the
mast's z axis.  The table's Ixy = 1.83e-3 for links 1 and 3 gives a tensor
that is not positive definite (Ix*Iy < Ixy^2), so it is set to 0.0 here.

Each arm is the example-robot-data Panda (link/joint names prefixed with
'left_'/'right_', finger links and joints removed, meshes untouched).

Usage:  python robots/build_dual_panda.py [--check]
        --check exits 1 if robots/dual_panda.urdf differs from what would be written.
"""
import importlib.metadata
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

OUT = Path(__file__).resolve().parent / "dual_panda.urdf"
HALF_PI = repr(math.pi / 2)
FINGERS = {"panda_leftfinger", "panda_rightfinger"}

# name, parent joint axis, joint origin z from previous joint, mass, COM along link,
# [Ix, Iy, Iz, Ixy, Ixz, Iyz] in the along-link frame (Table 3.1, Ixy fixed for 1 and 3)
BASE = [
    ("1", "1 0 0", 0.0, 0.49, 0.129, [1.54e-4, 3e-3, 3e-3, 0.0, -1.4e-5, 0.0]),
    ("2", "0 1 0", 0.258, 2.38, 0.049, [8.9e-2, 4.5e-2, 4.5e-2, 2.17e-5, 2.5e-7, 2.1e-7]),
    ("3", "1 0 0", 0.098, 0.49, 0.129, [1.54e-4, 3e-3, 3e-3, 0.0, -1.4e-5, 0.0]),
    ("4", "0 1 0", 0.258, 33.70, 0.095, [2.02, 0.63, 1.51, 0.0, -1.31e-5, -3e-3]),
]


def sub(parent, tag, **attrib):
    return ET.SubElement(parent, tag, {k: str(v) for k, v in attrib.items()})


def link(robot, name):
    return sub(robot, "link", name=name)


def fixed(robot, name, parent, child, xyz="0 0 0", rpy="0 0 0"):
    j = sub(robot, "joint", name=name, type="fixed")
    sub(j, "origin", xyz=xyz, rpy=rpy)
    sub(j, "parent", link=parent)
    sub(j, "child", link=child)


def det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def check_inertia(name, a):
    """Positive definite (leading minors) and triangle inequality (principal
    moments), the latter as: S = tr(I)/2 * E - I positive semidefinite."""
    I = [[a["ixx"], a["ixy"], a["ixz"]], [a["ixy"], a["iyy"], a["iyz"]], [a["ixz"], a["iyz"], a["izz"]]]
    assert I[0][0] > 0 and I[0][0] * I[1][1] - I[0][1] ** 2 > 0 and det3(I) > 0, f"{name}: inertia not PD"
    t = (I[0][0] + I[1][1] + I[2][2]) / 2
    S = [[(t if r == c else 0.0) - I[r][c] for c in range(3)] for r in range(3)]
    eps = -1e-12
    for i, j in ((0, 1), (0, 2), (1, 2)):
        assert S[i][i] >= eps and S[i][i] * S[j][j] - S[i][j] ** 2 >= eps, f"{name}: triangle inequality"
    assert det3(S) >= eps, f"{name}: triangle inequality"


def add_base(robot):
    link(robot, "world")
    link(robot, "pedestal_top")
    fixed(robot, "pedestal_joint", "world", "pedestal_top", xyz="0 0 0.3")
    robot.append(ET.Comment(" Table 3.1 Ixy = 1.83e-3 of base_link1/base_link3 set to 0.0 "
                            "(tensor not positive definite otherwise) "))
    parent = "pedestal_top"
    for i, axis, z, mass, com, (ix, iy, iz, ixy, ixz, iyz) in BASE:
        lk = link(robot, f"base_link{i}")
        inertial = sub(lk, "inertial")
        sub(inertial, "origin", xyz=f"0 0 {com!r}", rpy=f"0 -{HALF_PI} 0")
        sub(inertial, "mass", value=repr(mass))
        sub(inertial, "inertia", ixx=repr(ix), ixy=repr(ixy), ixz=repr(ixz),
            iyy=repr(iy), iyz=repr(iyz), izz=repr(iz))
        j = sub(robot, "joint", name=f"base_j{i}", type="revolute")
        sub(j, "origin", xyz=f"0 0 {z!r}", rpy="0 0 0")
        sub(j, "parent", link=parent)
        sub(j, "child", link=f"base_link{i}")
        sub(j, "axis", xyz=axis)
        sub(j, "limit", lower="-0.3", upper="0.3", effort="0", velocity="1.0")
        parent = f"base_link{i}"


def add_arm(robot, panda, prefix, xyz, rpy):
    fixed(robot, f"{prefix}mount", "base_link4", f"{prefix}panda_link0", xyz=xyz, rpy=rpy)
    for el in panda:
        if not isinstance(el.tag, str) or el.tag not in ("link", "joint"):
            continue
        if el.tag == "link" and el.get("name") in FINGERS:
            continue
        if el.tag == "joint" and el.find("child").get("link") in FINGERS:
            continue
        el = ET.fromstring(ET.tostring(el))  # deep copy
        el.set("name", prefix + el.get("name"))
        for tag in ("parent", "child"):
            node = el.find(tag)
            if node is not None:
                node.set("link", prefix + node.get("link"))
        robot.append(el)
    link(robot, f"{prefix}tool")
    fixed(robot, f"{prefix}tool_joint", f"{prefix}panda_hand_tcp", f"{prefix}tool")


def build():
    dist = importlib.metadata.distribution("example-robot-data")
    share = Path(dist.locate_file("cmeel.prefix/share"))
    panda = ET.parse(share / "example-robot-data/robots/panda_description/urdf/panda.urdf").getroot()
    robot = ET.Element("robot", name="dual_panda")
    robot.append(ET.Comment(f" GENERATED by robots/build_dual_panda.py from example-robot-data "
                            f"{dist.version} panda.urdf; do not edit by hand "))
    add_base(robot)
    add_arm(robot, panda, "left_", "-0.25 0 0.14", f"0 0 {math.pi!r}")
    add_arm(robot, panda, "right_", "0.25 0 0.14", "0 0 0")

    names = [l.get("name") for l in robot.iter("link")]
    assert len(names) == len(set(names)), "duplicate link names"
    for lk in robot.iter("link"):
        inertia = lk.find("inertial/inertia")
        if inertia is None:
            continue
        a = {k: float(v) for k, v in inertia.attrib.items()}
        if float(lk.find("inertial/mass").get("value")) == 0.0 and not any(a.values()):
            continue  # massless frame link (panda_link8, panda_hand_tcp)
        check_inertia(lk.get("name"), a)
    revolute = [j.get("name") for j in robot.iter("joint") if j.get("type") != "fixed"]
    assert len(revolute) == 18 and all(j.get("type") == "revolute" for j in robot.iter("joint")
                                       if j.get("type") != "fixed"), revolute

    ET.indent(robot, space="  ")
    return b'<?xml version="1.0" ?>\n' + ET.tostring(robot, encoding="unicode").encode("utf-8") + b"\n"


def main(argv):
    data = build()
    if "--check" in argv:
        if not OUT.exists() or OUT.read_bytes() != data:
            print(f"{OUT} is out of date; run python robots/build_dual_panda.py")
            return 1
        print(f"{OUT} is up to date")
        return 0
    OUT.write_bytes(data)
    print(f"wrote {OUT}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
