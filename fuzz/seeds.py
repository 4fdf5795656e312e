#!/usr/bin/env python3
"""Seed corpora for the fuzz targets, made small from the bundled samples and the
real capture files (a fuzzer mutates small inputs far faster than megabytes).

usage: seeds.py OUT_DIR [REAL_DIR]; writes OUT_DIR/<target>/<name>."""
import os
import struct
import sys

here = os.path.dirname(os.path.abspath(__file__))
root = os.path.dirname(here)
out = sys.argv[1]
real = sys.argv[2] if len(sys.argv) > 2 else os.path.join(root, "tests", "data", "real")


def put(target, name, data):
    d = os.path.join(out, target)
    os.makedirs(d, exist_ok=True)
    if isinstance(data, str):
        data = data.encode()
    # Byte 0 of every reader target is its option flags.
    if target not in ("config", "prepare", "kernel"):
        data = b"\x00" + data
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)


def head_lines(path, n):
    with open(path, "rb") as f:
        return b"".join(f.readlines()[:n])


def real_files(ext):
    if not os.path.isdir(real):
        return []
    return sorted(os.path.join(real, f) for f in os.listdir(real) if f.endswith(ext))


# furi CSV: the first rows of a few samples, and a tiny hand-made one.
samples = os.path.join(root, "samples")
natives = []
for story in sorted(os.listdir(os.path.join(samples, "sessions"))):
    folder = os.path.join(samples, "sessions", story)
    natives.append(os.path.join(folder, sorted(os.listdir(folder))[0]))
    teacher = os.path.join(samples, "teacher", story)
    natives.append(os.path.join(teacher, sorted(f for f in os.listdir(teacher) if f.endswith(".csv"))[0]))
for i, path in enumerate(natives):
    put("native_csv", f"sample{i}.csv", head_lines(path, 12))
    # For preparation: long enough for the standing pose (0.5 s at 60 Hz).
    put("prepare", f"sample{i}.csv", head_lines(path, 80))
put("native_csv", "tiny.csv", "# comment\nframe,time,L_ASI_x,L_ASI_y,L_ASI_z,b_x,b_y,b_z\n0,0.00,1,2,3,,NaN,\n1,0.01,4,5,6,7,8,9\n")

# TRC: the first rows of each real file (the counts then disagree: a warning).
for path in real_files(".trc"):
    put("trc", os.path.basename(path), head_lines(path, 30))

# Qualisys TSV and BVH: the fixtures of tests/data (every layout), cut short.
fixtures = os.path.join(root, "tests", "data")
for name in sorted(os.listdir(os.path.join(fixtures, "qualisys"))):
    put("qualisys_tsv", name, head_lines(os.path.join(fixtures, "qualisys", name), 16))
for name in sorted(os.listdir(os.path.join(fixtures, "bvh"))):
    put("bvh", name, head_lines(os.path.join(fixtures, "bvh", name), 170))

# Vicon Nexus CSV.
for path in real_files(".csv"):
    put("vicon_csv", os.path.basename(path), head_lines(path, 30))

# Motive CSV has no real file here: the layout of Motive 1.23 and 1.25 exports.
for version, parent in (("1.23", ""), ("1.25", ",Parent,,,,,,,,,,,\n")):
    put("motive_csv", f"motive{version}.csv",
        "\ufeffFormat Version,%s,Take Name,\"Take, 1\",Capture Frame Rate,120.000000,Export Frame Rate,60.000000,"
        "Total Exported Frames,3,Rotation Type,Quaternion,Length Units,Meters,Coordinate Space,Global\n\n"
        ",Type,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body,Rigid Body Marker,Rigid Body Marker,Rigid Body Marker,Marker,Marker,Marker\n"
        ",Name,Fan,Fan,Fan,Fan,Fan,Fan,Fan,Fan:M1,Fan:M1,Fan:M1,Dancer:LFHD,Dancer:LFHD,Dancer:LFHD\n"
        ",ID,1,1,1,1,1,1,1,\"1\",\"1\",\"1\",2,2,2\n%s"
        ",,Rotation,Rotation,Rotation,Rotation,Position,Position,Position,Position,Position,Position,Position,Position,Position\n"
        "Frame,Time (Seconds),X,Y,Z,W,X,Y,Z,X,Y,Z,X,Y,Z\n"
        "0,0.000000,0.1,0.2,0.3,0.9,9,9,9,8,8,8,0.1,1.5,0.2\n"
        "1,0.016667,0.1,0.2,0.3,0.9,9,9,9,8,8,8,,,\n"
        "2,0.033333,0.1,0.2,0.3,0.9,9,9,9,8,8,8,0.12,1.5,0.2\n" % (version, parent))


# C3D: each real file cut to its first 5 frames, with the header saying so.
def shrink_c3d(data, frames=5):
    block = data[0]
    proc = data[(block - 1) * 512 + 3]
    big = proc == 86
    u16 = ">H" if big else "<H"
    word = lambda n: struct.unpack_from(u16, data, 2 * n - 2)[0]
    points, analog, first, data_start = word(2), word(3), word(4), word(9)
    # The sign of the scale (float storage when negative) is the top bit of its
    # first stored byte for MIPS, of byte 2 for DEC (halves swapped), of byte 4 for Intel.
    sign_byte = {84: 15, 85: 13, 86: 12}[proc]
    is_float = data[sign_byte] & 0x80 != 0
    frame_bytes = (points * 4 + analog) * (4 if is_float else 2)
    end = (data_start - 1) * 512 + frames * frame_bytes
    out = bytearray(data[:end])
    struct.pack_into(u16, out, 8, first + frames - 1)
    return bytes(out)


for path in real_files(".c3d"):
    with open(path, "rb") as f:
        data = f.read()
    try:
        put("c3d", os.path.basename(path), shrink_c3d(data))
    except (IndexError, struct.error, KeyError):
        pass

# Marker sets and furi.toml.
configs = {
    "furi.toml": '[markers]\npreset = "paper32"\n[markers.roles]\nwaist_back = ["LPSI", "RPSI"]\nfan = "FAN1"\n\n'
                 '[analysis]\nup = "z"\nstanding = 0.5\nmax_gap = 0.25\nlowpass = 6.0\ncriterion = "anchored"\n',
    "markers.toml": 'preset = "plug-in-gait"\n[roles]\nwaist_back = ["LPSI", "RPSI"]\nfan = "FAN1"\n',
    "custom.toml": '[roles]\nhead_left = "2"\nwaist_back = "19"\nwaist_left = "20"\nwaist_right = "21"\n',
    "cmu.toml": 'preset = "cmu41"\n',
    "analysis.toml": '[analysis]\nup = "-x"\ncriterion = "features"\n',
}
for name, text in configs.items():
    put("config", name, text)

# The kernel: dims - 1, frames - 1 of the reference, then little-endian f32 values
# (the reference, then the session): smooth random walks of a few shapes.
def walk(frames, dims, seed):
    state = seed
    pos = [0.0] * dims
    out = []
    for _ in range(frames):
        for k in range(dims):
            state = (state * 6364136223846793005 + 1442695040888963407) % (1 << 64)
            pos[k] += ((state >> 40) / float(1 << 24)) - 0.5
            out.append(pos[k])
    return out


for dims, m, n in [(1, 5, 20), (3, 17, 50), (4, 16, 41), (7, 33, 70), (30, 20, 45), (40, 9, 30)]:
    values = walk(m, dims, 1) + walk(n, dims, 2)
    put("kernel", f"walk_d{dims}_m{m}_n{n}", bytes([dims - 1, m - 1]) + struct.pack(f"<{len(values)}f", *values))
