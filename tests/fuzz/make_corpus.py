#!/usr/bin/python3
"""Writes the fuzz targets' seed corpora into tests/fuzz/corpus/<target>/ (deterministic: the
same bytes on every run; the files are committed, this script says where they came from).

  python3 tests/fuzz/make_corpus.py            # rewrite tests/fuzz/corpus/
  python3 tests/fuzz/make_corpus.py --check    # exit 1 if the committed corpus differs

npy/npz seeds are written by numpy itself (np.lib.format.write_array, the code behind np.save
and np.savez), so they are numpy's format, not ours; zip members get numpy's layout with a
fixed 1980-01-01 timestamp. Audio seeds are RIFF/WAVE and AIFF files built from the format
specifications with struct. YAML seeds are the project's shipped files (job files, G1
description, keypoint map, skeleton maps) plus small variants that reach other branches. BVH
seeds are the real CMU clips of ../shared/data/cmu_mocap/ cut to a few frames (hierarchy and
rows kept byte for byte, the `Frames:` line set to the rows kept; CMU's data is free to use) and
handwritten files of each shape io/bvh.h accepts, written by bvh_text() below.
"""
import io
import os
import struct
import sys
import zipfile

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
CORPUS = os.path.join(HERE, "corpus")


def npy_bytes(a, version=None):
    buf = io.BytesIO()
    np.lib.format.write_array(buf, np.asanyarray(a), version=version, allow_pickle=False)
    return buf.getvalue()


def npz_bytes(arrays, compressed=False):
    buf = io.BytesIO()
    mode = zipfile.ZIP_DEFLATED if compressed else zipfile.ZIP_STORED
    with zipfile.ZipFile(buf, "w", compression=mode) as z:
        for key, a in arrays:
            info = zipfile.ZipInfo(key + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = mode
            with z.open(info, "w", force_zip64=True) as f:  # as np.savez writes members
                np.lib.format.write_array(f, np.asanyarray(a), allow_pickle=False)
    return buf.getvalue()


def rng_floats(n, seed, dtype=np.float32):
    return np.random.default_rng(seed).standard_normal(n).astype(dtype)


def npy_seeds():
    s = {
        "f4_3x4.npy": npy_bytes(rng_floats(12, 1).reshape(3, 4)),
        "f8_vec.npy": npy_bytes(rng_floats(5, 2, np.float64)),
        "i4_scalar.npy": npy_bytes(np.int32(30)),
        "i8_2x2x2.npy": npy_bytes(np.arange(8, dtype=np.int64).reshape(2, 2, 2)),
        "u1_empty.npy": npy_bytes(np.zeros((0, 3), np.uint8)),
        "b1.npy": npy_bytes(np.array([True, False, True])),
        "U9_scalar.npy": npy_bytes(np.array("smplx2020")),
        "U3_vec.npy": npy_bytes(np.array(["ab", "cde"])),
        "u4.npy": npy_bytes(np.array([1, 2, 3], np.uint32)),
        "i2.npy": npy_bytes(np.array([-1, 2], np.int16)),
        "v2.npy": npy_bytes(rng_floats(4, 3), version=(2, 0)),
        "v3.npy": npy_bytes(np.array(["x"]), version=(3, 0)),
        "fortran.npy": npy_bytes(np.asfortranarray(rng_floats(6, 4).reshape(2, 3))),
        "big_endian.npy": npy_bytes(rng_floats(3, 5).astype(">f4")),
        "f2.npy": npy_bytes(np.array([1.5], np.float16)),
    }
    return s


def npz_seeds():
    poses = rng_floats(4 * 165, 6).reshape(4, 165)
    trans = rng_floats(12, 7, np.float64).reshape(4, 3)
    beat2 = [("poses", poses), ("trans", trans), ("betas", rng_floats(10, 8)),
             ("model", np.array("smplx2020")), ("gender", np.array("neutral")),
             ("mocap_frame_rate", np.array(30, np.int32))]
    return {
        "beat2_stored.npz": npz_bytes(beat2),
        "beat2_deflated.npz": npz_bytes(beat2, compressed=True),
        "one_member.npz": npz_bytes([("trans", trans)]),
        "empty.npz": npz_bytes([]),
        "fortran_member.npz": npz_bytes([("poses", np.asfortranarray(poses[:, :6]))]),
    }


def riff(chunks, form=b"WAVE"):
    body = b"".join(cid + struct.pack("<I", len(d)) + d + (b"\0" if len(d) % 2 else b"")
                    for cid, d in chunks)
    return b"RIFF" + struct.pack("<I", 4 + len(body)) + form + body


def wav(samples, rate, channels, fmt_tag, bits, extra_chunks=()):
    block = channels * bits // 8
    fmt = struct.pack("<HHIIHH", fmt_tag, channels, rate, rate * block, block, bits)
    if fmt_tag == 1:
        scale = (1 << (bits - 1)) - 1
        ints = [int(round(max(-1.0, min(1.0, x)) * scale)) for x in samples]
        if bits == 16:
            data = struct.pack("<%dh" % len(ints), *ints)
        else:  # 24-bit little-endian
            data = b"".join(struct.pack("<i", v)[:3] for v in ints)
        chunks = [(b"fmt ", fmt)]
    else:  # IEEE float; non-PCM formats carry cbSize and a fact chunk
        data = struct.pack("<%df" % len(samples), *samples)
        chunks = [(b"fmt ", fmt + struct.pack("<H", 0)),
                  (b"fact", struct.pack("<I", len(samples) // channels))]
    return riff(chunks + list(extra_chunks) + [(b"data", data)])


def aiff(samples, rate):
    # AIFF: big-endian PCM16; the rate is an 80-bit IEEE extended float.
    def ext80(v):
        e = 16383 + 31
        m = int(v)
        while m < (1 << 31):
            m <<= 1
            e -= 1
        return struct.pack(">HQ", e, m << 32)
    ints = [int(round(x * 32767)) for x in samples]
    comm = struct.pack(">hIh", 1, len(ints), 16) + ext80(rate)
    ssnd = struct.pack(">II", 0, 0) + struct.pack(">%dh" % len(ints), *ints)
    body = b"COMM" + struct.pack(">I", len(comm)) + comm + b"SSND" + struct.pack(">I", len(ssnd)) + ssnd
    return b"FORM" + struct.pack(">I", 4 + len(body)) + b"AIFF" + body


def audio_seeds():
    t = np.arange(400) / 16000.0
    tone = list((0.5 * np.sin(2 * np.pi * 220 * t)).astype(np.float32))
    stereo = [v for x in tone[:200] for v in (x, -x)]
    keep, r16, r8 = b"\x00", b"\x01", b"\x02"  # first byte: target rate (see audio_fuzz.cc)
    return {
        "float_16k_keep.wav": keep + wav(tone, 16000, 1, 3, 32),
        "float_16k_to16k.wav": r16 + wav(tone, 16000, 1, 3, 32),
        "pcm16_16k.wav": keep + wav(tone, 16000, 1, 1, 16),
        "pcm16_stereo_44k_to16k.wav": r16 + wav(stereo, 44100, 2, 1, 16),
        "pcm24_48k_to8k.wav": r8 + wav(tone[:240], 48000, 1, 1, 24),
        "list_chunk.wav": keep + wav(tone[:50], 16000, 1, 1, 16,
                                     [(b"LIST", b"INFOISFT\x06\0\0\0ikeer\0")]),
        "zero_frames.wav": keep + wav([], 16000, 1, 3, 32),
        "pcm16.aiff": keep + aiff(tone[:100], 16000),
    }


def read(rel):
    with open(os.path.join(ROOT, rel), "rb") as f:
        return f.read()


def job_seeds():
    demo = read("configs/demo.yaml")
    s = {"demo.yaml": demo}
    for name in sorted(os.listdir(os.path.join(ROOT, "configs", "variants"))):
        if name.endswith(".yaml"):
            s["variant_" + name] = read("configs/variants/" + name)
    s["beat2_g1.yaml"] = read("configs/beat2_g1.yaml")
    s["demo_with_sets.yaml"] = demo + (b"\n#--set\nrun.threads=2\noutput.shard_max_mb=1\n"
                                       b"stages[1].params.max_float_s=0.5\ncorpus.limit=3\n"
                                       b"trim.policy=drop\n")
    s["anchors.yaml"] = (b"name: a\ncorpus: &c {format: beat2, path: x, splits: [train, val]}\n"
                         b"stages:\n  - &s {stage: load}\n  - stage: human_fk\n"
                         b"    params: {hands: false}\n"
                         b"output: {dir: out, shard_max_mb: 0.5, write_audio: false}\n"
                         b"extra: *c\n")
    s["scalar_stages.yaml"] = b"corpus: {path: x}\nstages: [load, human_fk]\nrun: {threads: 1}\n"
    return s


def robot_seeds():
    g1 = "configs/robots/unitree_g1_29dof/"
    yaml = read(g1 + "robot.yaml").replace(b"urdf: g1_29dof.urdf", b"urdf: robot.urdf")
    bundle = yaml + b"\n#==urdf==\n" + read(g1 + "g1_29dof.urdf") + b"\n#==collision==\n" + read(
        g1 + "collision.yaml")
    tiny_yaml = b"""name: tiny
urdf: robot.urdf
root_link: base
collision: collision.yaml
joints: [j1, j2]
points:
  tip: {link: l2, p: [0.0, 0.0, 0.3]}
  heel: {link: l2, p: [-0.05, 0.0, 0.3]}
feet:
  left: {link: l2, toe: tip, heel: heel, contact_points: [tip, heel]}
"""
    tiny_urdf = b"""<?xml version="1.0"?>
<robot name="tiny">
  <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0 0 0.1"/><mass value="0.5"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/><limit lower="-1" upper="1" effort="10" velocity="5"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.2" rpy="0.1 0 0"/><axis xyz="1 0 0"/><limit effort="10" velocity="5"/></joint>
</robot>
"""
    tiny_collision = b"""capsules:
  base:
    - {a: [0, 0, 0], b: [0, 0, 0.05], radius: 0.05}
  l2:
    - {a: [0, 0, 0], b: [0, 0, 0.3], radius: 0.02}
ignore_pairs: []
"""
    return {
        "g1.bundle": bundle,
        "tiny.bundle": tiny_yaml + b"\n#==urdf==\n" + tiny_urdf + b"\n#==collision==\n" + tiny_collision,
        "tiny_no_collision.bundle": tiny_yaml.replace(b"collision: collision.yaml\n", b"")
        + b"\n#==urdf==\n" + tiny_urdf,
    }


def keypoint_map_seeds():
    full = read("configs/keypoint_maps/g1_smplx.yaml")
    return {"g1_smplx.yaml": full}


CMU = os.path.normpath(os.path.join(ROOT, "..", "shared", "data", "cmu_mocap"))


def cmu_cut(name, first, count):
    """A real CMU clip cut to `count` frame rows from row `first` (the rest byte for byte)."""
    with open(os.path.join(CMU, name), "rb") as f:
        lines = f.read().split(b"\n")
    m = lines.index(b"MOTION")
    head = lines[:m + 1] + [b"Frames: %d" % count, lines[m + 2]]
    rows = lines[m + 3 + first:m + 3 + first + count]
    return b"\n".join(head + rows) + b"\n"


def bvh_text(joints, rows, frame_time=b"0.0333333", nl=b"\n", header_frames=None):
    """A BVH from (name, parent index, offset, channels) tuples (parents first; an End Site is
    a name None), then the rows (lists of numbers) as the file's frames."""
    children = {}
    for i, (_, parent, _, _) in enumerate(joints):
        children.setdefault(parent, []).append(i)
    out = [b"HIERARCHY"]

    def emit(i, depth):
        name, parent, offset, channels = joints[i]
        tab = b"\t" * depth
        if name is None:
            out.append(tab + b"End Site")
        else:
            out.append(tab + (b"ROOT " if parent < 0 else b"JOINT ") + name)
        out.append(tab + b"{")
        out.append(tab + b"\tOFFSET " + b" ".join(b"%g" % v for v in offset))
        if name is not None:
            out.append(tab + b"\tCHANNELS %d" % len(channels) +
                       b"".join(b" " + c for c in channels))
        for c in children.get(i, []):
            emit(c, depth + 1)
        out.append(tab + b"}")

    for r in children.get(-1, []):
        emit(r, 0)
    out += [b"MOTION", b"Frames: %d" % (len(rows) if header_frames is None else header_frames),
            b"Frame Time: " + frame_time]
    out += [b" ".join(b"%g" % v for v in row) for row in rows]
    return nl.join(out) + nl


ROT = [b"Zrotation", b"Yrotation", b"Xrotation"]
POS = [b"Xposition", b"Yposition", b"Zposition"]


def lafan1_joints():
    """LAFAN1's 22 joints (names as published; centimetres, Y up), every joint with 6 channels
    as LAFAN1 writes them, rough adult proportions."""
    spec = [(b"Hips", -1, (0, 90, 0)),
            (b"LeftUpLeg", 0, (10, -5, 0)), (b"LeftLeg", 1, (0, -42, 0)),
            (b"LeftFoot", 2, (0, -40, 0)), (b"LeftToe", 3, (0, -8, 14)),
            (b"RightUpLeg", 0, (-10, -5, 0)), (b"RightLeg", 5, (0, -42, 0)),
            (b"RightFoot", 6, (0, -40, 0)), (b"RightToe", 7, (0, -8, 14)),
            (b"Spine", 0, (0, 10, 0)), (b"Spine1", 9, (0, 12, 0)), (b"Spine2", 10, (0, 12, 0)),
            (b"Neck", 11, (0, 18, 0)), (b"Head", 12, (0, 10, 0)),
            (b"LeftShoulder", 11, (4, 14, 0)), (b"LeftArm", 14, (14, 0, 0)),
            (b"LeftForeArm", 15, (28, 0, 0)), (b"LeftHand", 16, (25, 0, 0)),
            (b"RightShoulder", 11, (-4, 14, 0)), (b"RightArm", 18, (-14, 0, 0)),
            (b"RightForeArm", 19, (-28, 0, 0)), (b"RightHand", 20, (-25, 0, 0))]
    return [(n, p, o, POS + ROT) for n, p, o in spec]


def lafan1_rows(count):
    g = np.random.default_rng(11)
    rows = []
    for t in range(count):
        row = []
        for j in range(22):
            row += [round(float(v), 4) for v in g.normal(0, 2, 3)]  # positions (cm)
            row += [round(float(v), 3) for v in g.normal(0, 15, 3)]  # rotations (degrees)
        rows.append(row)
    return rows


def bvh_seeds():
    chain = [(b"root", -1, (0, 0, 0), POS + ROT), (b"j1", 0, (0, 1, 0), ROT),
             (None, 1, (0, 1, 0), [])]
    one_row = [[0.5, 1, -0.25, 10, 20, 30, -5, 0, 5]]
    wide = [(b"root", -1, (0, 0, 0), [b"Yrotation"])] + [
        (b"j%d" % i, 0, (i, 1, 0), []) for i in range(30)]
    deep = [(b"root", -1, (0, 0, 0), [b"Xrotation"])] + [
        (b"d%d" % i, i, (0, 1, 0), [b"Xrotation"]) for i in range(8)]
    s = {
        "cmu_01_01_3frames.bvh": cmu_cut("01_01.bvh", 0, 3),
        "cmu_01_03_2frames.bvh": cmu_cut("01_03.bvh", 1000, 2),
        "lafan1_like_2frames.bvh": bvh_text(lafan1_joints(), lafan1_rows(2)),
        "chain.bvh": bvh_text(chain, one_row),
        "chain_crlf.bvh": bvh_text(chain, one_row * 2, nl=b"\r\n"),
        "chain_cr.bvh": bvh_text(chain, one_row, nl=b"\r"),
        "zero_frames.bvh": bvh_text(chain, []),
        "frames_claim_1e9.bvh": bvh_text(chain, one_row * 2, header_frames=10**9),
        "wide_31_joints.bvh": bvh_text(wide, [[1.0]]),
        "deep_9.bvh": bvh_text(deep, [[float(i) for i in range(9)]]),
        "rows_50.bvh": bvh_text([(b"r", -1, (0, 0, 0), [b"Zposition"])],
                                [[0.01 * i] for i in range(50)], frame_time=b".0083333"),
        "two_roots.bvh": bvh_text([(b"a", -1, (0, 0, 0), ROT), (b"b", -1, (1, 0, 0), POS)],
                                  [[1, 2, 3, 4, 5, 6]]),
        # What io/bvh.h allows beyond the plain shape: a BOM, lower-case keywords, braces on the
        # name line, names with spaces and colons, 0-channel joints, several End Sites, tabs.
        "loose_syntax.bvh": (
            b"\xef\xbb\xbfhierarchy\nroot mixamorig:Hips {\n\toffset 0 0 0\n"
            b"\tchannels 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation\n"
            b"\tJOINT Left Arm {\n\t\tOFFSET 1 0 0\n\t\tCHANNELS 0\n"
            b"\t\tEnd Site {\n\t\t\tOFFSET 1 0 0\n\t\t}\n"
            b"\t\tEnd Site\n\t\t{\n\t\t\tOFFSET 0 1 0\n\t\t}\n\t}\n}\n"
            b"motion\nframes:\t1\nframe time:   .01\n+1.5 -2 3e-1 .5 5. 0\n"),
    }
    return s


def skeleton_map_seeds():
    sep = b"\n#==bvh==\n"
    cmu = read("configs/skeleton_maps/cmu.yaml")
    lafan = read("configs/skeleton_maps/lafan1.yaml")
    names = [b"pelvis: \"mixamorig:Hips\"", b"left_hip: \"Left Up Leg\""]
    small_map = b"skeleton: mixamo\njoints:\n  " + b"\n  ".join(names) + b"\n"
    small_bvh = bvh_text([(b"mixamorig:Hips", -1, (0, 0, 0), POS + ROT),
                          (b"Left Up Leg", 0, (1, -1, 0), ROT)], [[0, 1, 0, 5, 10, 15, 1, 2, 3]])
    return {
        "cmu.map": cmu + sep + cmu_cut("01_01.bvh", 0, 3),
        "cmu_moving.map": cmu + sep + cmu_cut("01_03.bvh", 1000, 2),
        "lafan1.map": lafan + sep + bvh_text(lafan1_joints(), lafan1_rows(2)),
        "cmu_map_only.yaml": cmu,
        # A partial map (most body joints unmapped) with quoted names: Resolve's error path.
        "partial_quoted.map": small_map + sep + small_bvh,
        "map_against_other_skeleton.map": lafan + sep + cmu_cut("01_01.bvh", 0, 1),
    }


TARGETS = {
    "npy": npy_seeds,
    "npz": npz_seeds,
    "audio": audio_seeds,
    "job_config": job_seeds,
    "robot": robot_seeds,
    "keypoint_map": keypoint_map_seeds,
    "bvh": bvh_seeds,
    "skeleton_map": skeleton_map_seeds,
}


def main():
    check = "--check" in sys.argv[1:]
    differs = []
    for target, make in TARGETS.items():
        folder = os.path.join(CORPUS, target)
        os.makedirs(folder, exist_ok=True)
        for name, data in sorted(make().items()):
            path = os.path.join(folder, name)
            old = open(path, "rb").read() if os.path.exists(path) else None
            if old != data:
                differs.append(path)
                if not check:
                    with open(path, "wb") as f:
                        f.write(data)
    if check and differs:
        print("corpus differs from make_corpus.py:\n  " + "\n  ".join(differs))
        return 1
    print("corpus: %s" % ("up to date" if not differs else "%d files written" % len(differs)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
