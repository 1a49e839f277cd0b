#!/usr/bin/env python3
"""Writes the Shadow Dexterous Hand models of safehands from one parameter table:

  robots/models/shadow_hand_right.urdf              the hand of Hand Over (both hands)
  robots/models/shadow_hand_left.urdf               the mirrored left hand (hand 1 of door and pen)
  robots/models/shadow_hand_{right,left}_lfj4_locked.urdf   LFJ4 range [0, 0] (door and pen tasks)
  robots/models/meshes/shadow_forearm_hull.obj      our convex forearm collision shape

The numbers are those of the OpenAI gym-robotics MJCF that Isaac Gym / Bi-DexHands load, with
the reference's mirror edits for the left hand (docs/design.md section 4);
no reference file is copied. Run it again after editing the table; the outputs are committed.

Conventions (reference section 2): a body's joint sits at the child frame origin, so the URDF
joint origin is the child body pose in its parent and the URDF axis is the MJCF axis. Capsules are
<safehands:capsule radius length> with length = 2 x the MJCF half-length, along local z.
"""
import math
import pathlib

ROOT = pathlib.Path(__file__).resolve().parent.parent / "robots" / "models"

# ---- the parameter table -------------------------------------------------------------------
# Bodies in the reference (Isaac Gym) order. Joint None = fixed. Orientation as URDF rpy.
# (body, parent, pos, rpy, joint, axis, range, mass, com, inertia (isotropic value or 6-tuple))
ISO_FINGER = 1e-5
BODIES = [
    ("mount", None, (0, 0, 0), (0, 0, 0), None, None, None, 0.1, (0, 0, 0), 0.001),
    # forearm inertia in its body frame (reference 5: computed from the MJCF principal axes)
    ("forearm", "mount", (0, 0.01, 0), (0, 0, 0), None, None, None, 4.0, (0.001, -0.002, 0.29),
     (0.0100, 0.009998, 0.007503, -4.7e-7, -1.5e-5, -7.85e-5)),
    ("wrist", "forearm", (0, 0, 0.256), (0, 0, 0), "WRJ1", (0, 1, 0), (-0.489, 0.140), 0.3, (0.003, 0, 0.016), 0.001),
    ("palm", "wrist", (0, 0, 0.034), (0, 0, 0), "WRJ0", (1, 0, 0), (-0.698, 0.489), 0.3, (0.006, 0, 0.036), 0.001),
]
KNUCKLE_X = {"ff": 0.033, "mf": 0.011, "rf": -0.011}
KNUCKLE_Z = {"ff": 0.095, "mf": 0.099, "rf": 0.095}
for f in ("ff", "mf", "rf"):
    F = f.upper()
    BODIES += [
        (f + "knuckle", "palm", (KNUCKLE_X[f], 0, KNUCKLE_Z[f]), (0, 0, 0), F + "J3", (0, 1, 0), (-0.349, 0.349),
         0.008, (0, 0, 0), ISO_FINGER),
        (f + "proximal", f + "knuckle", (0, 0, 0), (0, 0, 0), F + "J2", (1, 0, 0), (0, 1.571), 0.014, (0, 0, 0.023), ISO_FINGER),
        (f + "middle", f + "proximal", (0, 0, 0.045), (0, 0, 0), F + "J1", (1, 0, 0), (0, 1.571), 0.012,
         (0, 0, 0.011 if f == "ff" else 0.012), ISO_FINGER),
        (f + "distal", f + "middle", (0, 0, 0.025), (0, 0, 0), F + "J0", (1, 0, 0), (0, 1.571), 0.010, (0, 0, 0.015), ISO_FINGER),
    ]
BODIES += [
    ("lfmetacarpal", "palm", (-0.017, 0, 0.044), (0, 0, 0), "LFJ4", (0.571, 0, 0.821), (0, 0.785), 0.075,
     (-0.014, 0.001, 0.014), ISO_FINGER),
    ("lfknuckle", "lfmetacarpal", (-0.017, 0, 0.044), (0, 0, 0), "LFJ3", (0, 1, 0), (-0.349, 0.349), 0.008, (0, 0, 0), ISO_FINGER),
    ("lfproximal", "lfknuckle", (0, 0, 0), (0, 0, 0), "LFJ2", (1, 0, 0), (0, 1.571), 0.014, (0, 0, 0.023), ISO_FINGER),
    ("lfmiddle", "lfproximal", (0, 0, 0.045), (0, 0, 0), "LFJ1", (1, 0, 0), (0, 1.571), 0.012, (0, 0, 0.012), ISO_FINGER),
    ("lfdistal", "lfmiddle", (0, 0, 0.025), (0, 0, 0), "LFJ0", (1, 0, 0), (0, 1.571), 0.010, (0, 0, 0.015), ISO_FINGER),
    ("thbase", "palm", (0.034, -0.009, 0.029), (0, 0.785, 0), "THJ4", (0, 0, -1), (-1.047, 1.047), 0.010, (0, 0, 0), ISO_FINGER),
    ("thproximal", "thbase", (0, 0, 0), (0, 0, 0), "THJ3", (1, 0, 0), (0, 1.222), 0.016, (0, 0, 0.017), ISO_FINGER),
    ("thhub", "thproximal", (0, 0, 0.038), (0, 0, 0), "THJ2", (1, 0, 0), (-0.209, 0.209), 0.002, (0, 0, 0), ISO_FINGER),
    ("thmiddle", "thhub", (0, 0, 0), (0, 0, 0), "THJ1", (0, 1, 0), (-0.524, 0.524), 0.016, (0, 0, 0.016), ISO_FINGER),
    ("thdistal", "thmiddle", (0, 0, 0.032), (0, 0, 0), "THJ0", (0, 1, 0), (-1.571, 0), 0.016, (0, 0, 0.016), ISO_FINGER),
]

# Joint dynamics (reference 4): wrist damping 0.5, armature 0.005; all others 0.1, 0.001;
# frictionloss 0.001 everywhere.
def dynamics(joint):
    return (0.5, 0.005) if joint.startswith("WR") else (0.1, 0.001)
FRICTIONLOSS = 0.001

# Position servos in the action order (reference 7): joint, kp, force range (N m).
ACTUATORS = [
    ("WRJ1", 5, 4.785), ("WRJ0", 5, 2.175),
    ("FFJ3", 1, 0.9), ("FFJ2", 1, 0.9), ("FFJ1", 1, 0.7245),
    ("MFJ3", 1, 0.9), ("MFJ2", 1, 0.9), ("MFJ1", 1, 0.7245),
    ("RFJ3", 1, 0.9), ("RFJ2", 1, 0.9), ("RFJ1", 1, 0.7245),
    ("LFJ4", 1, 0.9), ("LFJ3", 1, 0.9), ("LFJ2", 1, 0.9), ("LFJ1", 1, 0.7245),
    ("THJ4", 1, 2.3722), ("THJ3", 1, 1.45), ("THJ2", 1, 0.99), ("THJ1", 1, 0.99), ("THJ0", 1, 0.81),
]

# Distal couplings (reference 8): 0.00705 J0 - 0.00805 J1 in [-0.001, 0.001].
COUPLINGS = [(f + "J0", f + "J1") for f in ("FF", "MF", "RF", "LF")]

# Collision shapes (reference 6): name, body, kind, size (capsule: radius, half-length; box:
# half-extents), pos, rpy, tag. Friction 1 on all.
GEOMS = [
    ("C_wrist", "wrist", "capsule", (0.015, 0.01), (0, 0, 0), (1.5708, 0, 0), ""),
    ("C_palm0", "palm", "box", (0.032, 0.0111, 0.049), (0.011, 0, 0.038), (0, 0, 0), "palm"),
    ("C_palm1", "palm", "box", (0.011, 0.0111, 0.025), (-0.032, 0, 0.014), (0, 0, 0), "palm"),
]
for f in ("ff", "mf", "rf", "lf"):
    GEOMS += [
        (f"C_{f}proximal", f + "proximal", "capsule", (0.01, 0.0225), (0, 0, 0.0225), (0, 0, 0), ""),
        (f"C_{f}middle", f + "middle", "capsule", (0.00805, 0.0125), (0, 0, 0.0125), (0, 0, 0), ""),
        (f"C_{f}distal", f + "distal", "capsule", (0.00705, 0.012), (0, 0, 0.012), (0, 0, 0), "fingertip"),
    ]
GEOMS += [
    ("C_lfmetacarpal", "lfmetacarpal", "box", (0.0095, 0.0111, 0.025), (-0.0165, 0, 0.01), (0, 0, 0), ""),
    ("C_thproximal", "thproximal", "capsule", (0.013, 0.019), (0, 0, 0.019), (0, 0, 0), ""),
    ("C_thmiddle", "thmiddle", "capsule", (0.011, 0.016), (0, 0, 0.016), (0, 0, 0), ""),
    ("C_thdistal", "thdistal", "capsule", (0.00918, 0.013), (0, 0, 0.013), (0, 0, 0), "fingertip"),
    ("V_thbase", "thbase", "box", (0.001, 0.001, 0.001), (0, 0, 0), (0, 0, 0), ""),
    ("V_thhub", "thhub", "box", (0.001, 0.001, 0.001), (0, 0, 0), (0, 0, 0), ""),
]
# The forearm: our own convex hull approximating the reference's (a loft of 16-gons through the
# measured radii: 0.0675 m up to z = 0.155, 0.052 at 0.2, 0.035 at the top, 0.228), placed as the
# reference places its hull: pos (0, 0.01, 0.04), rotated 1.57 about z.
FOREARM_RINGS = [(0.0, 0.0675), (0.155, 0.0675), (0.2, 0.052), (0.228, 0.035)]
FOREARM_HULL = ("C_forearm", "forearm", "meshes/shadow_forearm_hull.obj", (0, 0.01, 0.04), (0, 0, 1.57), "forearm")

# Frictionless hand-internal pairs (reference 6, condim 1); the duplicate entry of the file is
# listed once.
PAIRS = [
    ("C_ffdistal", "C_thdistal"), ("C_ffmiddle", "C_thdistal"), ("C_ffproximal", "C_thdistal"),
    ("C_mfproximal", "C_thdistal"), ("C_mfdistal", "C_thdistal"), ("C_rfdistal", "C_thdistal"),
    ("C_lfdistal", "C_thdistal"), ("C_palm0", "C_thdistal"), ("C_mfdistal", "C_ffdistal"),
    ("C_rfdistal", "C_mfdistal"), ("C_lfdistal", "C_rfdistal"), ("C_mfproximal", "C_ffproximal"),
    ("C_rfproximal", "C_mfproximal"), ("C_lfproximal", "C_rfproximal"), ("C_lfdistal", "C_mfdistal"),
    ("C_lfdistal", "C_rfmiddle"), ("C_lfmiddle", "C_rfdistal"), ("C_lfmiddle", "C_rfmiddle"),
]


# ---- the left hand: the reference's mirror edits (docs/design.md section 4) -------------------------
def left_hand(bodies, geoms):
    """Knuckle x offsets negated; lfmetacarpal at x = +0.047; thbase at (-0.036, -0.009, 0.029)
    rotated -0.785 about y; THJ2, THJ1, THJ0 axes negated. Inferred, not stated: the palm and
    lfmetacarpal collision boxes and the palm-side centres of mass are mirrored in x too, so the
    collision shapes follow the mirrored palm."""
    out = []
    for b in bodies:
        name, parent, pos, rpy, joint, axis, rng, mass, com, inertia = b
        if name.endswith("knuckle") and parent == "palm":
            pos = (-pos[0], pos[1], pos[2])
        if name == "lfmetacarpal":
            pos = (0.047, pos[1], pos[2])
            com = (-com[0], com[1], com[2])
        if name == "thbase":
            pos, rpy = (-0.036, -0.009, 0.029), (0, -0.785, 0)
        if joint in ("THJ2", "THJ1", "THJ0"):
            axis = tuple(-a for a in axis)
        if name in ("wrist", "palm"):
            com = (-com[0], com[1], com[2])
        out.append((name, parent, pos, rpy, joint, axis, rng, mass, com, inertia))
    mirrored = []
    for g in geoms:
        name, body, kind, size, pos, rpy, tag = g
        if name in ("C_palm0", "C_palm1", "C_lfmetacarpal"):
            pos = (-pos[0], pos[1], pos[2])
        mirrored.append((name, body, kind, size, pos, rpy, tag))
    return out, mirrored


# ---- writing --------------------------------------------------------------------------------
def fmt(v):
    return " ".join(f"{x:.10g}" for x in v)


def inertial(mass, com, inertia):
    if isinstance(inertia, tuple):
        ixx, iyy, izz, ixy, ixz, iyz = inertia
    else:
        ixx = iyy = izz = inertia
        ixy = ixz = iyz = 0
    return (f'    <inertial><origin xyz="{fmt(com)}"/><mass value="{mass:g}"/>'
            f'<inertia ixx="{ixx:g}" iyy="{iyy:g}" izz="{izz:g}" ixy="{ixy:g}" ixz="{ixz:g}" iyz="{iyz:g}"/></inertial>\n')


def urdf(name, side, bodies, geoms, lfj4_locked):
    lines = [f'<?xml version="1.0"?>\n<!-- generated by tools/gen_shadow_hand.py from its parameter table; do not edit -->\n'
             f'<!-- Shadow Dexterous Hand, {side} hand, as Isaac Gym / Bi-DexHands simulate it (see the generator) -->\n'
             f'<robot name="{name}" xmlns:safehands="https://safehands.dev/urdf">\n']
    for b in bodies:
        bname, parent, pos, rpy, joint, axis, rng, mass, com, inertia = b
        lines.append(f'  <link name="{bname}">\n' + inertial(mass, com, inertia))
        for g in geoms:
            gname, body, kind, size, gpos, grpy, tag = g
            if body != bname:
                continue
            tag_attr = f' safehands:tag="{tag}"' if tag and kind == "box" else ""
            if kind == "capsule":
                t = f' tag="{tag}"' if tag else ""
                lines.append(f'    <safehands:capsule name="{gname}" radius="{size[0]:g}" length="{2 * size[1]:g}" '
                             f'xyz="{fmt(gpos)}" rpy="{fmt(grpy)}"{t} contype="1" conaffinity="0"/>\n')
            else:
                lines.append(f'    <collision name="{gname}"{tag_attr} safehands:contype="1" safehands:conaffinity="0">'
                             f'<origin xyz="{fmt(gpos)}" rpy="{fmt(grpy)}"/>'
                             f'<geometry><box size="{fmt([2 * s for s in size])}"/></geometry></collision>\n')
        if bname == FOREARM_HULL[1]:
            gname, _, mesh, gpos, grpy, tag = FOREARM_HULL
            lines.append(f'    <collision name="{gname}" safehands:tag="{tag}" safehands:contype="1" safehands:conaffinity="0">'
                         f'<origin xyz="{fmt(gpos)}" rpy="{fmt(grpy)}"/>'
                         f'<geometry><mesh filename="{mesh}"/></geometry></collision>\n')
        lines.append("  </link>\n")
    effort = {a: e for a, _, e in ACTUATORS}
    for b in bodies:
        bname, parent, pos, rpy, joint, axis, rng, mass, com, inertia = b
        if parent is None:
            continue
        if joint is None:
            lines.append(f'  <joint name="{bname}_weld" type="fixed"><parent link="{parent}"/><child link="{bname}"/>'
                         f'<origin xyz="{fmt(pos)}" rpy="{fmt(rpy)}"/></joint>\n')
            continue
        lo, hi = (0.0, 0.0) if (lfj4_locked and joint == "LFJ4") else rng
        damping, armature = dynamics(joint)
        # the velocity limit is not in the reference; it is stored, not enforced
        lines.append(f'  <joint name="{joint}" type="revolute"><parent link="{parent}"/><child link="{bname}"/>'
                     f'<origin xyz="{fmt(pos)}" rpy="{fmt(rpy)}"/><axis xyz="{fmt(axis)}"/>'
                     f'<limit lower="{lo:g}" upper="{hi:g}" effort="{effort.get(joint, 0.9):g}" velocity="10"/>'
                     f'<dynamics damping="{damping:g}" friction="{FRICTIONLOSS:g}"/>'
                     f'<safehands:armature value="{armature:g}"/></joint>\n')
    for joint, kp, e in ACTUATORS:
        lines.append(f'  <safehands:actuator name="A_{joint}" joint="{joint}" kp="{kp:g}" kd="0" effort="{e:g}"/>\n')
    for follower, leader in COUPLINGS:
        lines.append(f'  <safehands:coupling follower="{follower}" leader="{leader}" follower_coef="0.00705" '
                     f'leader_coef="-0.00805" lower="-0.001" upper="0.001"/>\n')
    for a, b in PAIRS:
        lines.append(f'  <safehands:contact_pair geom1="{a}" geom2="{b}" friction="0"/>\n')
    lines.append("</robot>\n")
    return "".join(lines)


def forearm_hull_obj():
    n = 16
    v, f = [], []
    for z, r in FOREARM_RINGS:
        for k in range(n):
            a = 2 * math.pi * (k + 0.5) / n
            v.append((r * math.cos(a), r * math.sin(a), z))
    rings = len(FOREARM_RINGS)
    for ring in range(rings - 1):  # side quads as two triangles, outward winding
        for k in range(n):
            a, b = ring * n + k, ring * n + (k + 1) % n
            c, d = a + n, b + n
            f += [(a, b, d), (a, d, c)]
    for k in range(1, n - 1):  # bottom and top caps as fans
        f.append((0, k + 1, k))
        top = (rings - 1) * n
        f.append((top, top + k, top + k + 1))
    out = ["# generated by tools/gen_shadow_hand.py: our convex forearm collision hull, metres\n"]
    out += [f"v {x:.12f} {y:.12f} {z:.12f}\n" for x, y, z in v]
    out += [f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f]
    return "".join(out)


def main():
    (ROOT / "meshes").mkdir(parents=True, exist_ok=True)
    (ROOT / "meshes" / "shadow_forearm_hull.obj").write_text(forearm_hull_obj())
    left_bodies, left_geoms = left_hand(BODIES, GEOMS)
    for side, bodies, geoms in (("right", BODIES, GEOMS), ("left", left_bodies, left_geoms)):
        for locked in (False, True):
            name = f"shadow_hand_{side}" + ("_lfj4_locked" if locked else "")
            (ROOT / f"{name}.urdf").write_text(urdf(name, side, bodies, geoms, locked))
            print(f"wrote {ROOT / (name + '.urdf')}")


if __name__ == "__main__":
    main()
