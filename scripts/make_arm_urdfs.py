#!/usr/bin/python3
"""Writes robots/ur5.urdf, robots/panda.urdf, robots/wam7.urdf and
robots/wam7_ias.urdf from the
published tables below (docs/robot.md, "Robots of real arms").

    /usr/bin/python3 scripts/make_arm_urdfs.py [out_dir]   (default: robots/)

Every number in the files comes from a table in this script, each cited
where it is defined; derived numbers (cylinder inertias, Franka's joint
origins in URDF form) are computed here and say so in the files. No value was
downloaded: they were written from the cited documents as remembered, so check
them against the sources before relying on them for anything but studies
(the docs say which ones are approximate).
"""
import math
import os
import sys

import numpy as np

PI = math.pi


def num(v):
    """Shortest repr that round-trips (what dynkern writes too)."""
    v = float(v)
    return "0" if v == 0 else repr(v)


def triple(v):
    return " ".join(num(x) for x in v)


def check_inertia(name, inertia):
    """The simulator's rule: symmetric positive definite, triangle inequality."""
    i = np.asarray(inertia, dtype=float)
    assert np.allclose(i, i.T), name
    p = np.linalg.eigvalsh(i)
    assert p[0] > 0, f"{name}: not positive definite {p}"
    assert p[2] <= p[0] + p[1] + 1e-9 * p.sum(), f"{name}: triangle inequality {p}"


def inertial(mass, com, inertia, note):
    check_inertia(note, inertia)
    i = inertia
    return (f"    <!-- {note} -->\n"
            f"    <inertial>\n"
            f"      <origin xyz=\"{triple(com)}\" rpy=\"0 0 0\"/>\n"
            f"      <mass value=\"{num(mass)}\"/>\n"
            f"      <inertia ixx=\"{num(i[0][0])}\" ixy=\"{num(i[0][1])}\" ixz=\"{num(i[0][2])}\" "
            f"iyy=\"{num(i[1][1])}\" iyz=\"{num(i[1][2])}\" izz=\"{num(i[2][2])}\"/>\n"
            f"    </inertial>\n")


def joint(name, kind, parent, child, xyz, rpy, limit=None, dynamics=None, note=None):
    s = f"  <joint name=\"{name}\" type=\"{kind}\">\n"
    if note:
        s += f"    <!-- {note} -->\n"
    s += (f"    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n"
          f"    <origin xyz=\"{triple(xyz)}\" rpy=\"{triple(rpy)}\"/>\n")
    if kind != "fixed":
        s += "    <axis xyz=\"0 0 1\"/>\n"
    if limit:
        s += "    <limit " + " ".join(f"{k}=\"{num(v)}\"" for k, v in limit.items()) + "/>\n"
    if dynamics:
        s += "    <dynamics " + " ".join(f"{k}=\"{num(v)}\"" for k, v in dynamics.items()) + "/>\n"
    return s + "  </joint>\n"


def cylinder(mass, radius, length, axis):
    """Inertia of a uniform solid cylinder about its centre, its axis along
    coordinate `axis` (0 x, 1 y, 2 z): m r^2/2 axially, m(3r^2 + L^2)/12 across."""
    d = [mass * (3 * radius**2 + length**2) / 12.0] * 3
    d[axis] = mass * radius**2 / 2.0
    return [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]


def dh_chain(names, dh, links, limits, dynamics, sources):
    """Standard DH as URDF: per joint i a revolute joint about z of frame
    i-1 (no origin offset; theta_i = q_i), its moving link, and a fixed joint
    with origin F_i = Trans_z(d_i) Trans_x(a_i) Rot_x(alpha_i) -- xyz
    (a_i, 0, d_i), rpy (alpha_i, 0, 0) -- to the DH frame i, which carries the
    link's published inertial. dynkern merges the fixed joint into the link."""
    s = ""
    parent = names["base"]
    for i, ((a, alpha, d), (mass, com, inertia), lim, dyn) in enumerate(zip(dh, links, limits, dynamics), 1):
        jn, ln = names["joints"][i - 1], names["links"][i - 1]
        s += joint(jn, "revolute", parent, ln, [0, 0, 0], [0, 0, 0], lim, dyn,
                   note=f"joint {i}: about z of DH frame {i - 1}; limits: {sources['limits']}")
        s += f"  <link name=\"{ln}\"/>\n"
        s += joint(f"{ln}_dh", "fixed", ln, f"{ln}_dh_frame", [a, 0, d], [alpha, 0, 0],
                   note=f"DH row {i}: a = {num(a)} m, alpha = {num(alpha)} rad, d = {num(d)} m ({sources['dh']})")
        s += f"  <link name=\"{ln}_dh_frame\">\n" + inertial(mass, com, inertia, sources["links"][i - 1]) + "  </link>\n"
        parent = f"{ln}_dh_frame"
    return s


def ur5():
    # Universal Robots, "DH parameters for calculations of kinematics and
    # dynamics" (UR support article, UR5 / CB3 column): standard DH
    # (a, alpha, d), masses and centres of mass in the DH frames.
    dh = [(0.0, PI / 2, 0.089159), (-0.425, 0.0, 0.0), (-0.39225, 0.0, 0.0),
          (0.0, PI / 2, 0.10915), (0.0, -PI / 2, 0.09465), (0.0, 0.0, 0.0823)]
    mass = [3.7, 8.393, 2.275, 1.219, 1.219, 0.1879]
    com = [[0.0, -0.02561, 0.00193], [0.2125, 0.0, 0.11336], [0.15, 0.0, 0.0265],
           [0.0, -0.0018, 0.01634], [0.0, 0.0018, 0.01634], [0.0, 0.0, -0.001159]]
    # UR publishes no inertia tensors: uniform cylinders (APPROXIMATE), as
    # ROS-Industrial's ur_description does -- radius r, length L along the
    # link: links 1-3 r = 0.06 m, L = 0.15, 0.425, 0.39225 m; wrists r =
    # 0.045 m, L = 0.12 m; wrist 3 r = 0.0375 m, L = 0.0345 m. Axis in DH
    # frame i: the link's length along x for the arm links 2 and 3, along the
    # inboard joint axis z_{i-1} = (0, sin alpha_i, cos alpha_i) otherwise.
    shape = [(0.06, 0.15, 1), (0.06, 0.425, 0), (0.06, 0.39225, 0), (0.045, 0.12, 1), (0.045, 0.12, 1),
             (0.0375, 0.0345, 2)]
    links, notes = [], []
    for i in range(6):
        r, length, axis = shape[i]
        links.append((mass[i], com[i], cylinder(mass[i], r, length, axis)))
        notes.append(f"link {i + 1}: mass, com from UR's DH/dynamics article; inertia APPROXIMATE: uniform cylinder "
                     f"r = {num(r)} m, L = {num(length)} m along {'xyz'[axis]} of DH frame {i + 1}")
    # UR5 technical specifications: every joint +-360 deg, 180 deg/s. Efforts:
    # ROS-Industrial ur_description (150 N m base/shoulder/elbow, 28 N m wrists).
    lim = [dict(lower=-2 * PI, upper=2 * PI, effort=e, velocity=PI) for e in (150, 150, 150, 28, 28, 28)]
    names = {"base": "base_link",
             "joints": ["shoulder_pan_joint", "shoulder_lift_joint", "elbow_joint", "wrist_1_joint", "wrist_2_joint",
                        "wrist_3_joint"],
             "links": ["shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link",
                       "wrist_3_link"]}
    sources = {"dh": "UR's DH article, UR5", "links": notes,
               "limits": "UR5 data sheet (+-360 deg, 180 deg/s); effort from ROS-Industrial ur_description"}
    return header("ur5", "UR5-like 6-DOF arm",
                  ["Kinematics, masses, centres of mass: Universal Robots, 'DH parameters for calculations of",
                   "kinematics and dynamics' (UR support article), UR5 (CB3).",
                   "Inertia tensors: APPROXIMATE uniform cylinders (UR publishes none), as in ROS-Industrial's",
                   "ur_description. Joint friction: none published (0).",
                   "Joint limits: UR5 technical specifications; efforts from ur_description."], names["base"]) + \
        dh_chain(names, dh, links, lim, [None] * 6, sources)


def panda():
    # Franka Emika, "Robot and interface specifications" (FCI documentation):
    # Craig's modified DH, row i = (a_{i-1}, d_i, alpha_{i-1}); row 8 the flange.
    mdh = [(0.0, 0.333, 0.0), (0.0, 0.0, -PI / 2), (0.0, 0.316, PI / 2), (0.0825, 0.0, PI / 2),
           (-0.0825, 0.384, -PI / 2), (0.0, 0.0, PI / 2), (0.088, 0.0, PI / 2), (0.0, 0.107, 0.0)]
    # Franka's limits (same document): q min / max (rad), qd max (rad/s), tau max (N m).
    q_min = [-2.8973, -1.7628, -2.8973, -3.0718, -2.8973, -0.0175, -2.8973]
    q_max = [2.8973, 1.7628, 2.8973, -0.0698, 2.8973, 3.7525, 2.8973]
    qd_max = [2.1750, 2.1750, 2.1750, 2.1750, 2.6100, 2.6100, 2.6100]
    tau_max = [87, 87, 87, 87, 12, 12, 12]
    # Gaz, Cognetti, Oliva, Robuffo Giordano, De Luca, "Dynamic identification
    # of the Franka Emika Panda robot with retrieval of feasible parameters
    # using penalty-based optimization", IEEE RA-L 4(4):4147-4154, 2019: masses,
    # centres of mass and inertia about the COM (Ixx, Iyy, Izz, Ixy, Ixz, Iyz)
    # in the modified-DH frames i.
    gaz = [
        (4.970684, [3.875e-3, 2.081e-3, -4.762e-2], [0.70337, 0.70661, 9.117e-3, -1.39e-4, 6.772e-3, 1.9169e-2]),
        (0.646926, [-3.141e-3, -2.872e-2, 3.495e-3], [7.962e-3, 2.811e-2, 2.5995e-2, -3.925e-3, 1.0254e-2, 7.04e-4]),
        (3.228604, [2.7518e-2, 3.9252e-2, -6.6502e-2], [3.7242e-2, 3.6155e-2, 1.083e-2, -4.761e-3, -1.1396e-2, -1.2805e-2]),
        (3.587895, [-5.317e-2, 1.04419e-1, 2.7454e-2], [2.5853e-2, 1.9552e-2, 2.8323e-2, 7.796e-3, -1.332e-3, 8.641e-3]),
        (1.225946, [-1.1953e-2, 4.1065e-2, -3.8437e-2], [3.5549e-2, 2.9474e-2, 8.627e-3, -2.117e-3, -4.037e-3, 2.29e-4]),
        (1.666555, [6.0149e-2, -1.4117e-2, -1.0517e-2], [1.964e-3, 4.354e-3, 5.433e-3, 1.09e-4, -1.158e-3, 3.41e-4]),
        (0.735522, [1.0517e-2, -4.252e-3, 6.1597e-2], [1.2516e-2, 1.0027e-2, 4.815e-3, -4.28e-4, -1.196e-3, -7.41e-4]),
    ]
    # Gaz et al.'s friction is a sigmoid phi1/(1 + exp(-phi2 (qd + phi3))) -
    # phi1/(1 + exp(-phi2 phi3)), which saturates at about +-phi1/2: dynkern's
    # Coulomb term c = phi1/2 is an APPROXIMATION of it (no viscous term).
    phi1 = [0.54615, 0.87224, 0.64068, 1.2794, 0.83904, 0.30301, 0.56489]
    s = ""
    parent = "panda_link0"
    for i in range(8):
        a, d, alpha = mdh[i]
        # Rot_x(alpha) Trans_x(a) Trans_z(d) = Trans(a, -d sin alpha, d cos alpha) Rot_x(alpha).
        xyz = [a, -d * math.sin(alpha), d * math.cos(alpha)]
        xyz = [0.0 if abs(x) < 1e-15 else x for x in xyz]
        child = f"panda_link{i + 1}"
        note = (f"modified DH row {i + 1}: a = {num(a)} m, d = {num(d)} m, alpha = {num(alpha)} rad (Franka's "
                f"specifications); origin = Rot_x(alpha) Trans_x(a) Trans_z(d)")
        if i == 7:
            s += joint("panda_joint8", "fixed", parent, child, xyz, [alpha, 0, 0], note=note + "; the flange")
            s += f"  <link name=\"{child}\"/>\n"
            break
        lim = dict(lower=q_min[i], upper=q_max[i], effort=tau_max[i], velocity=qd_max[i])
        dyn = dict(damping=0.0, friction=phi1[i] / 2)
        s += joint(f"panda_joint{i + 1}", "revolute", parent, child, xyz, [alpha, 0, 0], lim, dyn,
                   note=note + "; limits: Franka's specifications; friction: APPROXIMATE, phi1/2 of Gaz et al. "
                               f"(phi1 = {num(phi1[i])} N m)")
        m, c, (ixx, iyy, izz, ixy, ixz, iyz) = gaz[i]
        inertia = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]
        s += f"  <link name=\"{child}\">\n" + inertial(m, c, inertia, f"link {i + 1}: Gaz et al. 2019, RA-L") + "  </link>\n"
        parent = child
    return header("panda", "Panda-like 7-DOF arm",
                  ["Kinematics and joint limits: Franka Emika, 'Robot and interface specifications' (modified DH).",
                   "Masses, centres of mass, inertias: Gaz et al., IEEE RA-L 4(4):4147-4154, 2019 (identified,",
                   "physically feasible). Coulomb friction: APPROXIMATE, half the amplitude phi1 of their sigmoid",
                   "friction model. No hand: the chain ends at the flange (panda_link8)."], "panda_link0") + s


def wam7_ias():
    """The WAM as the IAS real data set (Nguyen-Tuong et al.) sees it: its
    torques match the DH model with gravity along +z of the DH base frame
    (docs/robot.md), so the base hangs from a 'world' link turned by pi about x."""
    text = wam7()
    mount = ("  <link name=\"world\"/>\n"
             "  <joint name=\"ias_mount\" type=\"fixed\">\n"
             "    <!-- gravity along +z of wam_base: the sign convention of the IAS real WAM data -->\n"
             "    <parent link=\"world\"/>\n    <child link=\"wam_base\"/>\n"
             "    <origin xyz=\"0 0 0\" rpy=\"" + num(PI) + " 0 0\"/>\n  </joint>\n")
    text = text.replace("<robot name=\"wam7\">\n", "<robot name=\"wam7_ias\">\n" + mount, 1)
    return text.replace("Barrett WAM 7-DOF arm (no hand).", "Barrett WAM 7-DOF arm (no hand), mounted as in the IAS real data set.", 1)


def wam7():
    # Barrett Technology, WAM arm documentation ("WAM Kinematics" / the DH
    # table of the 7-DOF WAM, as in libbarrett's wam7 configuration): standard
    # DH (a, alpha, d), theta_i = q_i; d7 = 0.06 m to the tool plate (no hand).
    dh = [(0.0, -PI / 2, 0.0), (0.0, PI / 2, 0.0), (0.045, -PI / 2, 0.55), (-0.045, PI / 2, 0.0),
          (0.0, -PI / 2, 0.3), (0.0, PI / 2, 0.0), (0.0, 0.0, 0.06)]
    # Barrett Technology, "WAM Inertial Specifications" (AC-02; libbarrett's
    # wam7w configuration): per link mass (kg), centre of mass (m) and inertia
    # about the COM (kg m^2), in DH frame i.
    spec = [
        (10.76768767, [-0.00443422, 0.12189039, -0.00066489],
         [[0.13488033, -0.00213041, -0.00012485], [-0.00213041, 0.11328369, 0.00068555], [-0.00012485, 0.00068555, 0.09046330]]),
        (3.87493756, [-0.00236983, 0.03105614, 0.01542114],
         [[0.02140958, 0.00027172, 0.00002461], [0.00027172, 0.01377875, -0.00181920], [0.00002461, -0.00181920, 0.01558906]]),
        (1.80228141, [-0.03825858, 0.20750770, 0.00003309],
         [[0.05911077, -0.00249612, 0.00000738], [-0.00249612, 0.00324550, -0.00001767], [0.00000738, -0.00001767, 0.05927043]]),
        (2.40016804, [0.00498512, -0.00022942, 0.13271662],
         [[0.01491672, 0.00001741, -0.00150604], [0.00001741, 0.01482922, -0.00002109], [-0.00150604, -0.00002109, 0.00294463]]),
        (0.12376019, [0.00008921, 0.00511217, 0.00435824],
         [[0.00005029, 0.00000020, -0.00000005], [0.00000020, 0.00007582, -0.00000359], [-0.00000005, -0.00000359, 0.00006270]]),
        (0.41797364, [-0.00012262, -0.01703194, 0.02468336],
         [[0.00055516, 0.00000061, -0.00000074], [0.00000061, 0.00024367, -0.00004590], [-0.00000074, -0.00004590, 0.00045358]]),
        (0.06864753, [-0.00007974, 0.00016313, -0.00323552],
         [[0.00003773, -0.00000019, 0.0], [-0.00000019, 0.00003806, 0.0], [0.0, 0.0, 0.00007408]]),
    ]
    # Barrett's joint ranges for the 7-DOF WAM (APPROXIMATE: as remembered
    # from the WAM user manual); no velocity or effort limits given.
    ranges = [(-2.6, 2.6), (-2.0, 2.0), (-2.8, 2.8), (-0.9, 3.1), (-4.76, 1.24), (-1.6, 1.6), (-3.0, 3.0)]
    names = {"base": "wam_base", "joints": [f"wam_j{i}" for i in range(1, 8)], "links": [f"wam_link{i}" for i in range(1, 8)]}
    lim = [dict(lower=lo, upper=hi, effort=0, velocity=0) for lo, hi in ranges]
    sources = {"dh": "Barrett WAM 7-DOF DH table",
               "links": [f"link {i}: Barrett, WAM Inertial Specifications (AC-02)" for i in range(1, 8)],
               "limits": "Barrett WAM user manual, APPROXIMATE; effort and velocity 0 = not given"}
    return header("wam7", "Barrett WAM 7-DOF arm (no hand)",
                  ["Kinematics: Barrett Technology's standard DH table of the 7-DOF WAM (libbarrett's wam7).",
                   "Masses, centres of mass, inertias: Barrett, 'WAM Inertial Specifications' (AC-02), in DH frames.",
                   "Joint ranges: APPROXIMATE (WAM user manual). Not modelled: motor rotor inertias reflected",
                   "through the cable drives, and friction (none published; both matter on the real arm)."],
                  names["base"]) + dh_chain(names, dh, spec, lim, [None] * 7, sources)


def header(name, title, lines, base):
    text = "\n".join("     " + l for l in lines)
    return (f"<?xml version=\"1.0\"?>\n<!-- {title}. Written by scripts/make_arm_urdfs.py; do not edit by hand.\n"
            f"{text}\n     Sources and approximations: docs/robot.md, \"Robots of real arms\". -->\n"
            f"<robot name=\"{name}\">\n  <link name=\"{base}\"/>\n")


def main():
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "robots")
    os.makedirs(out, exist_ok=True)
    for name, make in (("ur5", ur5), ("panda", panda), ("wam7", wam7), ("wam7_ias", wam7_ias)):
        with open(os.path.join(out, f"{name}.urdf"), "w") as f:
            f.write(make() + "</robot>\n")
        print(f"wrote {os.path.join(out, name + '.urdf')}")


if __name__ == "__main__":
    main()
