#!/usr/bin/env python3
"""Writes the Qualisys TSV and BVH fixtures of tests/data (see README.md there).

Deterministic: running it again gives the same files. Run from the repository root:
    python3 tests/data/make_fixtures.py
"""

import math
import os

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SAMPLE = os.path.join(ROOT, "samples/sessions/fuji_musume/s1_take1.csv")


# ---------------------------------------------------------------- Qualisys TSV

def sample_frames(count):
    """The first `count` frames of a bundled sample: labels and rows (None = gap)."""
    with open(SAMPLE) as f:
        header = f.readline().strip().split(",")
        labels = [h[:-2] for h in header[2::3]]
        rows = []
        for _ in range(count):
            cells = f.readline().strip().split(",")[2:]
            row = []
            for m in range(len(labels)):
                xyz = cells[3 * m:3 * m + 3]
                row.append(None if xyz[0] == "" else tuple(float(v) for v in xyz))
            rows.append(row)
    return labels, rows


def qtm_z_up(p):
    """furi's y-up sample coordinates in QTM's default frame (z up, right-handed)."""
    x, y, z = p
    return (z, x, y)


def tsv_header(labels, frames, types=True, events=False):
    lines = [
        f"NO_OF_FRAMES\t{frames}",
        "NO_OF_CAMERAS\t12",
        f"NO_OF_MARKERS\t{len(labels)}",
        "FREQUENCY\t60",
        "NO_OF_ANALOG\t0",
        "ANALOG_FREQUENCY\t0",
        "DESCRIPTION\t--",
        "TIME_STAMP\t2024-03-18, 14:02:51.120\t5321.40219876",
        "DATA_INCLUDED\t3D",
    ]
    if events:
        lines.append("EVENT\tstart\t1\t0.000")
    lines.append("MARKER_NAMES\t" + "\t".join(labels))
    if types:
        kinds = ["Measured", "Measured", "Gap-filled", "Measured", "Virtual"]
        lines.append("TRAJECTORY_TYPES\t" + "\t".join(kinds[i % len(kinds)] for i in range(len(labels))))
    return "\n".join(lines) + "\n"


def write_tsv(name, frame_and_time, column_header, per_frame_types, frames=40):
    labels, rows = sample_frames(frames)
    text = tsv_header(labels, frames, types=column_header, events=column_header)
    if column_header:
        cells = ["Frame", "Time"] if frame_and_time else []
        for l in labels:
            cells += [f"{l} X", f"{l} Y", f"{l} Z"]
            if per_frame_types:
                cells.append(f"{l} Type")
        text += "\t".join(cells) + "\t\n"
    for f, row in enumerate(rows):
        cells = [str(f + 1), f"{f / 60:.5f}"] if frame_and_time else []
        for p in row:
            if p is None:
                cells += ["0.000", "0.000", "0.000"]
                if per_frame_types:
                    cells.append("-")
            else:
                cells += [f"{v:.3f}" for v in qtm_z_up(p)]
                if per_frame_types:
                    cells.append("Measured")
        text += "\t".join(cells) + "\t\n"
    with open(os.path.join(HERE, "qualisys", name), "w", newline="\n") as f:
        f.write(text)


def write_tsv_refused():
    sixdof = (
        "NO_OF_FRAMES\t2\nNO_OF_CAMERAS\t12\nNO_OF_MARKERS\t4\nFREQUENCY\t100\nNO_OF_ANALOG\t0\n"
        "ANALOG_FREQUENCY\t0\nDESCRIPTION\t--\nTIME_STAMP\t2024-03-18, 14:02:51\nDATA_INCLUDED\t6D\n"
        "NO_OF_BODIES\t1\nBODY_NAMES\tfan\n"
        "Frame\tTime\tfan X\tfan Y\tfan Z\tRoll\tPitch\tYaw\tResidual\n"
        "1\t0.00000\t10.0\t20.0\t900.0\t0.1\t0.2\t0.3\t0.8\n2\t0.01000\t10.5\t20.1\t900.2\t0.1\t0.2\t0.3\t0.8\n"
    )
    skeleton = (
        "NO_OF_FRAMES\t2\nNO_OF_CAMERAS\t12\nFREQUENCY\t100\nDATA_INCLUDED\tSkeleton\nSKELETON\tQ\n"
        "Frame\tTime\tQ_Hips X\tQ_Hips Y\tQ_Hips Z\tQ_Hips QX\tQ_Hips QY\tQ_Hips QZ\tQ_Hips QW\n"
        "1\t0.00000\t0.0\t0.0\t950.0\t0\t0\t0\t1\n2\t0.01000\t0.0\t0.0\t950.0\t0\t0\t0\t1\n"
    )
    for name, text in [("qtm_6dof.tsv", sixdof), ("qtm_skeleton.tsv", skeleton)]:
        with open(os.path.join(HERE, "qualisys", name), "w", newline="\n") as f:
            f.write(text)


# ---------------------------------------------------------------- BVH

# A skeleton as (name, parent, offset in cm, y up, facing +z, left +x). The names are
# given by role; each naming spells them its own way.
SKELETON = [
    ("hips", None, (0, 95, 0)),
    ("l_hip", "hips", (9, -4, 0)),
    ("l_knee", "l_hip", (0, -43, 0)),
    ("l_ankle", "l_knee", (0, -42, 0)),
    ("l_toe", "l_ankle", (0, -6, 12)),
    ("r_hip", "hips", (-9, -4, 0)),
    ("r_knee", "r_hip", (0, -43, 0)),
    ("r_ankle", "r_knee", (0, -42, 0)),
    ("r_toe", "r_ankle", (0, -6, 12)),
    ("spine", "hips", (0, 10, 0)),
    ("thorax", "spine", (0, 12, 0)),
    ("chest", "thorax", (0, 12, 0)),
    ("neck", "chest", (0, 14, 0)),
    ("head", "neck", (0, 10, 0)),
    ("l_clav", "chest", (3, 11, 0)),
    ("l_shoulder", "l_clav", (14, 0, 0)),
    ("l_elbow", "l_shoulder", (28, 0, 0)),
    ("l_wrist", "l_elbow", (25, 0, 0)),
    ("r_clav", "chest", (-3, 11, 0)),
    ("r_shoulder", "r_clav", (-14, 0, 0)),
    ("r_elbow", "r_shoulder", (-28, 0, 0)),
    ("r_wrist", "r_elbow", (-25, 0, 0)),
]
END_SITES = {"head": (0, 18, 0), "l_toe": (0, 0, 5), "r_toe": (0, 0, 5), "l_wrist": (9, 0, 0), "r_wrist": (-9, 0, 0)}

NAMINGS = {
    "cmu": {
        "hips": "Hips", "l_hip": "LeftUpLeg", "l_knee": "LeftLeg", "l_ankle": "LeftFoot", "l_toe": "LeftToeBase",
        "r_hip": "RightUpLeg", "r_knee": "RightLeg", "r_ankle": "RightFoot", "r_toe": "RightToeBase",
        "spine": "Spine", "thorax": "Spine1", "chest": "Spine2", "neck": "Neck", "head": "Head",
        "l_clav": "LeftShoulder", "l_shoulder": "LeftArm", "l_elbow": "LeftForeArm", "l_wrist": "LeftHand",
        "r_clav": "RightShoulder", "r_shoulder": "RightArm", "r_elbow": "RightForeArm", "r_wrist": "RightHand",
    },
    "xsens": {
        "hips": "Hips", "l_hip": "LeftHip", "l_knee": "LeftKnee", "l_ankle": "LeftAnkle", "l_toe": "LeftToe",
        "r_hip": "RightHip", "r_knee": "RightKnee", "r_ankle": "RightAnkle", "r_toe": "RightToe",
        "spine": "Chest", "thorax": "Chest3", "chest": "Chest4", "neck": "Neck", "head": "Head",
        "l_clav": "LeftCollar", "l_shoulder": "LeftShoulder", "l_elbow": "LeftElbow", "l_wrist": "LeftWrist",
        "r_clav": "RightCollar", "r_shoulder": "RightShoulder", "r_elbow": "RightElbow", "r_wrist": "RightWrist",
    },
    "neuron": {
        "hips": "Hips", "l_hip": "LeftUpLeg", "l_knee": "LeftLeg", "l_ankle": "LeftFoot", "l_toe": "LeftFootEnd",
        "r_hip": "RightUpLeg", "r_knee": "RightLeg", "r_ankle": "RightFoot", "r_toe": "RightFootEnd",
        "spine": "Spine", "thorax": "Spine3", "chest": "Spine2", "neck": "Neck", "head": "Head",
        "l_clav": "LeftShoulder", "l_shoulder": "LeftArm", "l_elbow": "LeftForeArm", "l_wrist": "LeftHand",
        "r_clav": "RightShoulder", "r_shoulder": "RightArm", "r_elbow": "RightForeArm", "r_wrist": "RightHand",
    },
    "rokoko": {
        "hips": "Hips", "l_hip": "LeftThigh", "l_knee": "LeftShin", "l_ankle": "LeftFoot", "l_toe": "LeftToe",
        "r_hip": "RightThigh", "r_knee": "RightShin", "r_ankle": "RightFoot", "r_toe": "RightToe",
        "spine": "Spine1", "thorax": "Spine3", "chest": "Spine4", "neck": "Neck", "head": "Head",
        "l_clav": "LeftShoulder", "l_shoulder": "LeftArm", "l_elbow": "LeftForeArm", "l_wrist": "LeftHand",
        "r_clav": "RightShoulder", "r_shoulder": "RightArm", "r_elbow": "RightForeArm", "r_wrist": "RightHand",
    },
}


def pose(role, t):
    """Euler angles (degrees about x, y, z) of a joint at time t: still for 0.6 s,
    then the right elbow bends to 90 degrees, the left arm comes down to the side,
    the knees bend a little and the hips turn left."""
    s = 0.0 if t < 0.6 else min(1.0, (t - 0.6) / 0.4)
    if role == "r_elbow":
        return (0.0, 90.0 * s, 0.0)  # about y: the forearm swings to the front
    if role == "l_shoulder":
        return (0.0, 0.0, -70.0 * s)
    if role in ("l_knee", "r_knee"):
        return (20.0 * s, 0.0, 0.0)
    if role in ("l_hip", "r_hip"):
        return (-10.0 * s, 0.0, 0.0)
    if role == "hips":
        return (0.0, 30.0 * s, 0.0)
    if role == "head":
        return (10.0 * s, 0.0, 0.0)
    return (0.0, 0.0, 0.0)


def write_bvh(name, naming, order, rate, frames, scale, position_everywhere=False, crlf=False):
    names = NAMINGS[naming]
    children = {}
    for role, parent, _ in SKELETON:
        children.setdefault(parent, []).append(role)
    offsets = {role: off for role, _, off in SKELETON}
    rot_channels = [f"{a}rotation" for a in order]
    lines = ["HIERARCHY"]
    channel_roles = []

    def emit(role, depth):
        pad = "\t" * depth
        keyword = "ROOT" if depth == 0 else "JOINT"
        lines.append(f"{pad}{keyword} {names[role]}")
        lines.append(pad + "{")
        off = [v * scale for v in offsets[role]]
        lines.append(f"{pad}\tOFFSET {off[0]:.6f} {off[1]:.6f} {off[2]:.6f}")
        if depth == 0 or position_everywhere:
            lines.append(f"{pad}\tCHANNELS 6 Xposition Yposition Zposition " + " ".join(rot_channels))
            channel_roles.append((role, True))
        else:
            lines.append(f"{pad}\tCHANNELS 3 " + " ".join(rot_channels))
            channel_roles.append((role, False))
        for child in children.get(role, []):
            emit(child, depth + 1)
        if role in END_SITES:
            e = [v * scale for v in END_SITES[role]]
            lines.append(f"{pad}\tEnd Site")
            lines.append(pad + "\t{")
            lines.append(f"{pad}\t\tOFFSET {e[0]:.6f} {e[1]:.6f} {e[2]:.6f}")
            lines.append(pad + "\t}")
        lines.append(pad + "}")

    emit("hips", 0)
    lines.append("MOTION")
    lines.append(f"Frames: {frames}")
    lines.append(f"Frame Time: {1 / rate:.6f}")
    for f in range(frames):
        t = f / rate
        values = []
        for role, has_position in channel_roles:
            if has_position:
                p = list(offsets[role])
                if role == "hips":
                    p[2] += 20.0 * max(0.0, t - 0.6)  # walks forward after standing
                values += [v * scale for v in p]
            angles = dict(zip("XYZ", pose(role, t)))
            values += [angles[a] for a in order]
        lines.append(" ".join(f"{v:.4f}" for v in values))
    eol = "\r\n" if crlf else "\n"
    with open(os.path.join(HERE, "bvh", name), "w", newline="") as f:
        f.write(eol.join(lines) + eol)


def main():
    os.makedirs(os.path.join(HERE, "qualisys"), exist_ok=True)
    os.makedirs(os.path.join(HERE, "bvh"), exist_ok=True)
    write_tsv("qtm_frame_time_header.tsv", True, True, False)
    write_tsv("qtm_types_per_frame.tsv", True, True, True)
    write_tsv("qtm_frame_time_no_header.tsv", True, False, False)
    write_tsv("qtm_coordinates_only.tsv", False, False, False)
    write_tsv_refused()
    write_bvh("cmu_zyx.bvh", "cmu", "ZYX", 120, 150, 1.0)
    write_bvh("xsens_zxy_crlf.bvh", "xsens", "ZXY", 60, 75, 1.0, crlf=True)
    write_bvh("neuron_yxz_displacement.bvh", "neuron", "YXZ", 60, 75, 1.0, position_everywhere=True)
    write_bvh("rokoko_xyz_metres.bvh", "rokoko", "XYZ", 100, 120, 0.01)


if __name__ == "__main__":
    main()
