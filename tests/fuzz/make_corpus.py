#!/usr/bin/python3
"""Writes the fuzz targets' seed corpora into tests/fuzz/corpus/<target>/ (deterministic: the
same bytes on every run; the files are committed, this script says where they came from).

  python3 tests/fuzz/make_corpus.py            # rewrite tests/fuzz/corpus/
  python3 tests/fuzz/make_corpus.py --check    # exit 1 if the committed corpus differs

npy/npz seeds are written by numpy itself (np.lib.format.write_array, the code behind np.save
and np.savez), so they are numpy's format, not ours; zip members get numpy's layout with a
fixed 1980-01-01 timestamp. Audio seeds are RIFF/WAVE and AIFF files built from the format
specifications with struct. YAML seeds are the project's shipped files (job files, G1
description, keypoint map) plus small variants that reach other branches.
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


TARGETS = {
    "npy": npy_seeds,
    "npz": npz_seeds,
    "audio": audio_seeds,
    "job_config": job_seeds,
    "robot": robot_seeds,
    "keypoint_map": keypoint_map_seeds,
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
