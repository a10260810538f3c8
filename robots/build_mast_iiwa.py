"""Generate robots/mast_iiwa.urdf: two KUKA LBR iiwa 14 arms on a 2-DoF stage on a 10 m mast.

The dual-arm telerobot of thesis Chapter 2 (Sec. 2.2, Figs. 2.2/2.3), metres, kg, rad:

    world --fixed (0,0,BASE_Z)--> mast_seg0 (segment 0, fixed to the mobile base)
      mast_j<k>x revolute x, mast_j<k>y revolute y at the top of segment k-1 (k = 1..6)
          -> mast_seg<k>                       (an elastic kinematic chain, EKC: 12 DoF)
    mast_seg6 top --fixed--> stage_base        (rotary unit of the stage)
      stage_yaw   revolute z                   -> stage_rail
      stage_slide prismatic x at (STAGE_R,0,0) -> stage_carriage (torso carrying the arms)
    stage_carriage --fixed--> stage_end        (the point x_s of eq. 2.10)
    stage_carriage --left_mount  (-0.25,0,0.15) yaw pi--> left_iiwa_link0  (faces -x)
    stage_carriage --right_mount ( 0.25,0,0.15) yaw 0 --> right_iiwa_link0 (faces +x)
    <side>_iiwa_link7 --fixed (0,0,0.045+TOOL)--> <side>_tool

Each universal joint of the mast is two revolute joints (x then y): pinocchio 4.1's
JointModelUniversal returns a wrong Coriolis matrix. 28 DoF: 12 mast + 2 stage + 2 x 7 arm.
The stage end sits STAGE_R = 0.8 m off the mast axis, so that the yaw joint moves x_s
tangentially and the slide radially: the stage can act on both horizontal directions.

iiwa 14 parameters (link offsets 0.1575, 0.2025, 0.2045, 0.2155, 0.1845, 0.2155, 0.081 m,
flange 0.045 m; masses 5, 5.76, 6.35, 3.5, 3.5, 3.5, 1.8, 1.2 kg; COM offsets and inertias;
effort 320, 320, 176, 176, 110, 40, 40 N m; limits) are taken from the iiwa14 description
published in drake (RobotLocomotion/drake, manipulation/models/iiwa_description, BSD-3-Clause);
the URDF text is our own. No meshes: the collision geometry is simple primitives (a cylinder
of radius 0.065 m along each iiwa link, shortened by its radius at both ends, tubes for the mast
segments, boxes for the stage), for wrenchplan's clearance check.

The thesis gives no mast data. Chosen here (MAST below): segment length 1.35 m (top of the
mast at z = 10.0 m), segment masses 80 (fixed) ... 18 kg, joint stiffness falling from 3.2e6
to 1.3e6 N m/rad up the mast and Rayleigh damping B = alpha M_f(0) + BETA K (2 % on the first
bending pair); with the arms at q = 0 the first two bending modes (eigenvalues of M_f^-1 K_f) are
at 1.42 Hz. The script writes the URDF and the robot spec mast_iiwa.yaml (K_f, B_f);
``--check`` verifies both and prints the modes and their damping ratios.

Usage:  python robots/build_mast_iiwa.py [--check]
        --check exits 1 if robots/mast_iiwa.urdf or robots/mast_iiwa.yaml differ from this script.
"""
import math
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

HERE = Path(__file__).resolve().parent
OUT = HERE / "mast_iiwa.urdf"
SPEC = HERE / "mast_iiwa.yaml"
PI = repr(math.pi)
HALF_PI = repr(math.pi / 2)

BASE_Z = 0.55          # top of the mobile base [m]
SEG_LEN = 1.35         # mast segment length [m]
# mass [kg], tube radius [m] per segment 0..6 (segment 0 fixed to the base)
MAST = [(80.0, 0.20), (60.0, 0.18), (50.0, 0.16), (40.0, 0.14), (32.0, 0.12), (25.0, 0.10), (18.0, 0.09)]
# stiffness of joints 1..6 [N m/rad], x and y equal (axisymmetric mast)
MAST_K = [3.2e6, 2.8e6, 2.4e6, 2.0e6, 1.6e6, 1.3e6]
# Rayleigh damping B_f = ALPHA_M M_f(q=0) + BETA K_f: ZETA1 on the first bending pair, at most
# ~0.25 on the stiffest modes (pure stiffness-proportional damping would give them a damping ratio
# of 2, which an explicit 1 kHz step -- wrenchplan verify --simulate -- cannot integrate)
ZETA1 = 0.02
BETA = 0.0005          # [s]
MAST_LIMIT = 0.05      # |q_f| bound [rad], for the planners

STAGE_R = 0.8          # stage end offset from the mast axis at stage_slide = 0 [m]
STAGE_H = 0.2          # stage height above the mast top [m]
STAGE = {"base": 30.0, "rail": 20.0, "carriage": 25.0}   # [kg]
STAGE_EFFORT = {"stage_yaw": 3000.0, "stage_slide": 3000.0}   # N m, N
TOOL = 0.10            # tool length beyond the flange [m]

# iiwa 14 (drake iiwa14 description): joint origin xyz, rpy; child link mass, COM, inertia diag
IIWA = [
    ("0 0 0.1575", "0 0 0", 5.76, "0 -0.03 0.12", (0.033, 0.0333, 0.0123)),
    ("0 0 0.2025", f"{HALF_PI} 0 {PI}", 6.35, "0.0003 0.059 0.042", (0.0305, 0.0304, 0.011)),
    ("0 0.2045 0", f"{HALF_PI} 0 {PI}", 3.5, "0 0.03 0.13", (0.025, 0.0238, 0.0076)),
    ("0 0 0.2155", f"{HALF_PI} 0 0", 3.5, "0 0.067 0.034", (0.017, 0.0164, 0.006)),
    ("0 0.1845 0", f"-{HALF_PI} {PI} 0", 3.5, "0.0001 0.021 0.076", (0.01, 0.0087, 0.00449)),
    ("0 0 0.2155", f"{HALF_PI} 0 0", 1.8, "0 0.0006 0.0004", (0.0049, 0.0047, 0.0036)),
    ("0 0.081 0", f"-{HALF_PI} {PI} 0", 1.2, "0 0 0.02", (0.001, 0.001, 0.001)),
]
IIWA_LINK0 = (5.0, "-0.1 0 0.07", (0.05, 0.06, 0.03))
IIWA_EFFORT = [320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0]
IIWA_LIMIT_DEG = [170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0]
IIWA_VEL = [1.48, 1.48, 1.75, 1.31, 2.27, 2.36, 2.36]
FLANGE = 0.045


def sub(parent, tag, **attrib):
    return ET.SubElement(parent, tag, {k: str(v) for k, v in attrib.items()})


def link(robot, name, mass=None, com="0 0 0", diag=(0.0, 0.0, 0.0)):
    lk = sub(robot, "link", name=name)
    if mass is not None:
        inertial = sub(lk, "inertial")
        sub(inertial, "origin", xyz=com, rpy="0 0 0")
        sub(inertial, "mass", value=repr(mass))
        sub(inertial, "inertia", ixx=repr(diag[0]), ixy="0", ixz="0", iyy=repr(diag[1]), iyz="0", izz=repr(diag[2]))
    return lk


def joint(robot, name, kind, parent, child, xyz="0 0 0", rpy="0 0 0", axis=None, limit=None):
    j = sub(robot, "joint", name=name, type=kind)
    sub(j, "origin", xyz=xyz, rpy=rpy)
    sub(j, "parent", link=parent)
    sub(j, "child", link=child)
    if axis is not None:
        sub(j, "axis", xyz=axis)
    if limit is not None:
        lo, hi, effort, vel = limit
        sub(j, "limit", lower=repr(lo), upper=repr(hi), effort=repr(effort), velocity=repr(vel))


IIWA_R = 0.065         # collision cylinder radius of the iiwa links [m] (the arm is about 0.13 m thick)


def collision_cylinder(lk, start, end, radius, trim):
    """A ``<collision>`` cylinder of ``radius`` on the segment ``start -> end`` (link frame),
    shortened by ``trim`` at both ends (so that links that meet at a joint do not touch)."""
    import numpy as np

    a, b = np.asarray(start, float), np.asarray(end, float)
    d = b - a
    length = float(np.linalg.norm(d)) - 2 * trim
    if length <= 0.01:
        return
    u = d / np.linalg.norm(d)
    # rotation taking z to u, as roll-pitch-yaw (pitch about y, then roll about x)
    pitch = math.atan2(float(u[0]), math.hypot(float(u[1]), float(u[2])))
    roll = math.atan2(-float(u[1]), float(u[2]))
    col = sub(lk, "collision")
    c = 0.5 * (a + b)
    sub(col, "origin", xyz=" ".join(repr(float(v)) for v in c), rpy=f"{float(roll)!r} {float(pitch)!r} 0")
    sub(sub(col, "geometry"), "cylinder", radius=repr(float(radius)), length=repr(float(length)))


def collision_box(lk, centre, size):
    col = sub(lk, "collision")
    sub(col, "origin", xyz=centre, rpy="0 0 0")
    sub(sub(col, "geometry"), "box", size=size)


def tube(mass, radius, length):
    """Thin-walled tube along z, COM at its middle: (Ixx, Iyy, Izz) [kg m^2]."""
    lateral = mass * (radius ** 2 / 2 + length ** 2 / 12)
    return (lateral, lateral, mass * radius ** 2)


def add_mast(robot):
    link(robot, "world")
    m0, r0 = MAST[0]
    seg0 = link(robot, "mast_seg0", m0, f"0 0 {SEG_LEN / 2!r}", tube(m0, r0, SEG_LEN))
    collision_cylinder(seg0, (0, 0, 0), (0, 0, SEG_LEN), r0, r0)
    joint(robot, "mast_base_joint", "fixed", "world", "mast_seg0", xyz=f"0 0 {BASE_Z!r}")
    for k in range(1, 7):
        mass, radius = MAST[k]
        link(robot, f"mast_ujoint{k}")   # massless cross of the universal joint
        seg = link(robot, f"mast_seg{k}", mass, f"0 0 {SEG_LEN / 2!r}", tube(mass, radius, SEG_LEN))
        collision_cylinder(seg, (0, 0, 0), (0, 0, SEG_LEN), radius, radius)
        lim = (-MAST_LIMIT, MAST_LIMIT, 0.0, 1.0)
        joint(robot, f"mast_j{k}x", "revolute", f"mast_seg{k - 1}", f"mast_ujoint{k}",
              xyz=f"0 0 {SEG_LEN!r}", axis="1 0 0", limit=lim)
        joint(robot, f"mast_j{k}y", "revolute", f"mast_ujoint{k}", f"mast_seg{k}", axis="0 1 0", limit=lim)


def add_stage(robot):
    link(robot, "stage_base", STAGE["base"], f"0 0 {STAGE_H / 2!r}", (0.6, 0.6, 0.8))  # inside the mast top: no collision
    joint(robot, "stage_mount", "fixed", "mast_seg6", "stage_base", xyz=f"0 0 {SEG_LEN!r}")
    link(robot, "stage_rail", STAGE["rail"], f"{STAGE_R / 2!r} 0 {STAGE_H!r}", (0.1, 0.5, 0.5))
    joint(robot, "stage_yaw", "revolute", "stage_base", "stage_rail", xyz=f"0 0 {STAGE_H / 2!r}",
          axis="0 0 1", limit=(-math.pi / 2, math.pi / 2, STAGE_EFFORT["stage_yaw"], 0.5))
    carriage = link(robot, "stage_carriage", STAGE["carriage"], "0 0 0.05", (0.4, 0.4, 0.6))
    collision_box(carriage, "0 0 0.05", "0.3 0.7 0.1")
    joint(robot, "stage_slide", "prismatic", "stage_rail", "stage_carriage", xyz=f"{STAGE_R!r} 0 {STAGE_H / 2!r}",
          axis="1 0 0", limit=(-0.3, 0.3, STAGE_EFFORT["stage_slide"], 0.3))
    link(robot, "stage_end")
    joint(robot, "stage_end_joint", "fixed", "stage_carriage", "stage_end")


def add_arm(robot, prefix, xyz, rpy):
    p = f"{prefix}iiwa_"
    mass, com, diag = IIWA_LINK0
    links = [link(robot, f"{p}link0", mass, com, diag)]
    joint(robot, f"{prefix}mount", "fixed", "stage_carriage", f"{p}link0", xyz=xyz, rpy=rpy)
    for i, (xyz_j, rpy_j, mass, com, diag) in enumerate(IIWA, start=1):
        # collision: a cylinder from this link's joint to the next joint (the tool for link 7)
        collision_cylinder(links[-1], (0, 0, 0), [float(v) for v in xyz_j.split()], IIWA_R, IIWA_R)
        links.append(link(robot, f"{p}link{i}", mass, com, diag))
        lim = math.radians(IIWA_LIMIT_DEG[i - 1])
        joint(robot, f"{p}joint{i}", "revolute", f"{p}link{i - 1}", f"{p}link{i}", xyz=xyz_j, rpy=rpy_j,
              axis="0 0 1", limit=(-lim, lim, IIWA_EFFORT[i - 1], IIWA_VEL[i - 1]))
    tool = link(robot, f"{prefix}tool")  # flange and tool: a tool body (may touch its own surface)
    collision_cylinder(tool, (0, 0, -(FLANGE + TOOL)), (0, 0, 0), IIWA_R * 0.8, IIWA_R)
    joint(robot, f"{prefix}tool_joint", "fixed", f"{p}link7", f"{prefix}tool", xyz=f"0 0 {FLANGE + TOOL!r}")


def build():
    robot = ET.Element("robot", name="mast_iiwa")
    robot.append(ET.Comment(" GENERATED by robots/build_mast_iiwa.py; do not edit by hand. iiwa 14 kinematic "
                            "and inertial parameters from drake's iiwa14 description (BSD-3-Clause) "))
    add_mast(robot)
    add_stage(robot)
    add_arm(robot, "left_", "-0.25 0 0.15", f"0 0 {PI}")
    add_arm(robot, "right_", "0.25 0 0.15", "0 0 0")
    names = [lk.get("name") for lk in robot.iter("link")]
    assert len(names) == len(set(names)), "duplicate link names"
    moving = [j for j in robot.iter("joint") if j.get("type") != "fixed"]
    assert len(moving) == 28, len(moving)
    ET.indent(robot, space="  ")
    return b'<?xml version="1.0" ?>\n' + ET.tostring(robot, encoding="unicode").encode("utf-8") + b"\n"


def mast_joint_names():
    return [f"mast_j{k}{ax}" for k in range(1, 7) for ax in "xy"]


def mast_mass_matrix():
    """``M_f`` (12 x 12) of the generated URDF at q = 0 [kg m^2]."""
    import numpy as np
    import pinocchio as pin

    model = pin.buildModelFromUrdf(str(OUT))
    data = model.createData()
    M = pin.crba(model, data, pin.neutral(model))
    M = np.triu(M) + np.triu(M, 1).T
    idx = [model.joints[model.getJointId(n)].idx_v for n in mast_joint_names()]
    return M[np.ix_(idx, idx)], model, data, idx


def stiffness_values():
    """``(K_f, B_f)`` (12 x 12) in the order of mast_joint_names(): diagonal K [N m/rad] and the
    Rayleigh damping ``alpha M_f(0) + BETA K`` [N m s/rad] with ``alpha`` set for ZETA1 on mode 1."""
    import numpy as np

    K = np.diag([k for k in MAST_K for _ in "xy"])
    Mf = mast_mass_matrix()[0]
    w1 = float(np.sqrt(np.min(np.linalg.eigvals(np.linalg.solve(Mf, K)).real)))
    alpha = 2.0 * w1 * (ZETA1 - BETA * w1 / 2.0)
    B = alpha * Mf + BETA * K
    return K, np.round(0.5 * (B + B.T), 3), alpha


def modal_damping():
    """Damping ratio of each undamped mode of (M_f, K_f) under B_f."""
    import numpy as np

    K, B, _ = stiffness_values()
    Mf = mast_mass_matrix()[0]
    w2, V = np.linalg.eig(np.linalg.solve(Mf, K))
    order = np.argsort(w2.real)
    V, w = V[:, order].real, np.sqrt(w2.real[order])
    return np.array([(V[:, i] @ B @ V[:, i]) / (2 * w[i] * (V[:, i] @ Mf @ V[:, i])) for i in range(len(w))])


def spec_text():
    """The robot spec mast_iiwa.yaml (generated: K_f, B_f depend on the URDF's M_f)."""
    import numpy as np

    K, B, alpha = stiffness_values()
    arm = [f"{s}_iiwa_joint{i}" for s in ("left", "right") for i in range(1, 8)]
    rows = "\n".join("  - [" + ", ".join(f"{x:.3f}" for x in row) + "]" for row in B)
    efforts = ", ".join(f"{k} {v:g}" for k, v in STAGE_EFFORT.items())
    return f"""# GENERATED by robots/build_mast_iiwa.py (do not edit by hand; python robots/build_mast_iiwa.py --check).
# wrenchplan robot spec: two KUKA LBR iiwa 14 arms on a 2-DoF stage on a 12-DoF elastic 10 m mast
# (thesis Chapter 2, Sec. 2.2, Figs. 2.2/2.3). Units: SI; mast joints revolute (N m/rad, N m s/rad),
# stage_yaw revolute (N m), stage_slide prismatic (N, m). The thesis gives no mast data: stiffness chosen
# for first bending modes near 1.4 Hz; damping Rayleigh, B_f = {alpha:.4f} M_f(q=0) + {BETA} K_f
# (damping ratio {ZETA1} on the first bending pair).
name: mast_iiwa
urdf: mast_iiwa.urdf           # relative to this file
package_dirs: []               # no meshes
flexible_joints: [{", ".join(mast_joint_names())}]
K_f: [{", ".join(f"{k:.1f}" for k in np.diag(K))}]   # N m/rad, diagonal
B_f:                           # N m s/rad, full 12 x 12 (Rayleigh)
{rows}
actuated_joints: [{", ".join(STAGE_EFFORT)},
                  {", ".join(arm[:7])},
                  {", ".join(arm[7:])}]
support_frame: left_tool       # support hand
task_frame: right_tool         # task tool tip
torque_limits: {{}}       # default +/- URDF effort (iiwa 320, 320, 176, 176, 110, 40, 40 N m; {efforts})
position_limits: {{}}
K_a_bounds:
  min_per_tau_lim: 1.0
  max_per_tau_lim: 12.0
collision:                     # consecutive mast segments meet at a universal joint (two joints apart)
  disabled_pairs: [{", ".join(f"[mast_seg{k}, mast_seg{k + 1}]" for k in range(6))}]
"""


def modes():
    """Natural frequencies [Hz] of the mast block at q = 0: sqrt(eig(M_f^-1 K_f)) / 2 pi,
    and the same with the gravity stiffness dg/dq added; the model's total mass [kg]."""
    import numpy as np
    import pinocchio as pin

    Mf, model, data, idx = mast_mass_matrix()
    K = stiffness_values()[0]
    Kg = pin.computeGeneralizedGravityDerivatives(model, data, pin.neutral(model))[np.ix_(idx, idx)]
    out = []
    for Kt in (K, K + Kg):
        lam = np.sort(np.linalg.eigvals(np.linalg.solve(Mf, Kt)).real)
        out.append(np.sqrt(np.maximum(lam, 0.0)) / (2 * math.pi))
    return out, float(sum(m for m, _ in MAST) + sum(STAGE.values())), float(pin.computeTotalMass(model))


def main(argv):
    data = build()
    if "--check" in argv:
        if not OUT.exists() or OUT.read_bytes() != data:
            print(f"{OUT} is out of date; run python robots/build_mast_iiwa.py")
            return 1
        if not SPEC.exists() or SPEC.read_text() != spec_text():
            print(f"{SPEC} is out of date; run python robots/build_mast_iiwa.py")
            return 1
        (f_k, f_kg), _, total = modes()
        print(f"{OUT} and {SPEC.name} are up to date; total mass {total:.1f} kg")
        print("mast modes at q=0, eig(M_f^-1 K_f) [Hz]: " + ", ".join(f"{f:.2f}" for f in f_k))
        print("with gravity stiffness dg/dq      [Hz]: " + ", ".join(f"{f:.2f}" for f in f_kg))
        print("modal damping ratios                  : " + ", ".join(f"{z:.3f}" for z in modal_damping()))
        return 0
    OUT.write_bytes(data)
    SPEC.write_text(spec_text())
    print(f"wrote {OUT} and {SPEC}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
