"""ikeer_data on shards written here (tarfile + numpy, ikeer's layout) whose values name their
own position, so every window's content has an exact oracle: motion[:, 0] = sample number,
motion[:, 1] = frame in the sample, mel[:, b] = frame, audio[i] = the source sample number
(samples start at frame_offset F, as trimmed pieces do). Also the representation helpers (r6,
quaternions) and the robot limits against independent computations. Needs numpy and torch.

    windows_test.py            (run by ctest; no ikeer binary needed)
"""

import io
import json
import os
import shutil
import struct
import sys
import tarfile
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(SRC, "python"))

import ikeer_data  # noqa: E402
from ikeer_data import ShardDataset  # noqa: E402

import torch  # noqa: E402

FPS, RATE = 30, 16000


def npy(a):
    b = io.BytesIO()
    np.save(b, a)
    return b.getvalue()


def wav(x, tag=3):
    data = x.astype("<f4").tobytes() if tag == 3 else x.astype("<i2").tobytes()
    width = 4 if tag == 3 else 2
    fmt = struct.pack("<HHIIHH", tag, 1, RATE, RATE * width, width, 8 * width)
    return (b"RIFF" + struct.pack("<I", 4 + 8 + len(fmt) + 8 + len(data)) + b"WAVE" +
            b"fmt " + struct.pack("<I", len(fmt)) + fmt + b"data" + struct.pack("<I", len(data)) +
            data)


def at(frame):
    return int(np.floor(frame * RATE / FPS + 0.5))


def add(tar, name, data):
    ti = tarfile.TarInfo(name)
    ti.size = len(data)
    tar.addfile(ti, io.BytesIO(data))


def write_run(root, shards=5, per_shard=2):
    """Samples seq0..: T = 70 + 37k frames, frame_offset 13k; returns {key: (T, F)}."""
    os.makedirs(os.path.join(root, "shards"))
    truth, entries, k = {}, [], 0
    for s in range(shards):
        url = f"shards/train-000-{s:05d}.tar"
        with tarfile.open(os.path.join(root, url), "w") as tar:
            for _ in range(per_shard):
                T, F, key = 70 + 37 * k, 13 * k, f"seq{k}"
                m = np.zeros((T, 38), np.float32)
                m[:, 0], m[:, 1] = k, np.arange(T)
                mel = np.tile(np.arange(T, dtype=np.float32)[:, None], (1, 80))
                add(tar, f"{key}.motion.npy", npy(m))
                add(tar, f"{key}.contacts.npy", npy(np.arange(2 * T).reshape(T, 2) % 3 == 0))
                add(tar, f"{key}.mel.npy", npy(mel))
                add(tar, f"{key}.audio.wav", wav(np.arange(at(F), at(F + T), dtype=np.float32)))
                add(tar, f"{key}.json", json.dumps({"key": key, "fps": FPS, "frames": T,
                                                    "frame_offset": F}).encode())
                truth[key] = (T, F)
                k += 1
        entries.append({"url": url, "nsamples": per_shard})
    with open(os.path.join(root, "train.index.json"), "w") as f:
        json.dump({"__kind__": "wids-shard-index-v1", "wids_version": 1, "name": "train",
                   "shardlist": entries}, f)
    return truth


class WindowsTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.mkdtemp(prefix="ikeer-windows-")
        self.truth = write_run(self.tmp)

    def tearDown(self):
        shutil.rmtree(self.tmp)

    def expected(self, W, H):
        return sorted((k, s) for k, (T, _) in self.truth.items() for s in range(0, T - W + 1, H))

    def check_window(self, w, W):
        k, st = w["__key__"], int(w["start"])
        T, F = self.truth[k]
        self.assertLessEqual(st + W, T)
        np.testing.assert_array_equal(w["motion"][:, 0], int(k[3:]))
        np.testing.assert_array_equal(w["motion"][:, 1], np.arange(st, st + W))
        np.testing.assert_array_equal(w["mel"][:, 5], np.arange(st, st + W))
        self.assertEqual(int(w["frame_offset"]), F + st)
        audio = np.asarray(w["audio"])
        self.assertEqual(len(audio), at(W))
        n = min(at(W), at(F + T) - at(F + st))  # past the sample's audio: zeros
        np.testing.assert_array_equal(audio[:n], np.arange(at(F + st), at(F + st) + n))
        np.testing.assert_array_equal(audio[n:], 0)

    def test_exact_windows_overlapping_and_not(self):
        for window_s, hop_s in ((1.0, 0.5), (2.0, 2.0), (1.0, 1.7)):
            W, H = round(window_s * FPS), round(hop_s * FPS)
            ds = ShardDataset(self.tmp, "train", window_s, hop_s,
                              fields=("motion", "mel", "audio"), seed=3, shuffle_buffer=16)
            got = []
            for w in ds:
                self.check_window(w, W)
                got.append((w["__key__"], w["start"]))
            self.assertEqual(sorted(got), self.expected(W, H))
            self.assertEqual(ds.num_windows(), len(got))

    def test_workers_and_ranks_partition_the_windows(self):
        W, H = 30, 15
        for readers in (1, 2, 3, 4):
            ids = []
            for r in range(readers):
                ds = ShardDataset(self.tmp, "train", 1.0, 0.5, fields=("motion",), seed=2,
                                  rank=r, world_size=readers)
                ids += [(w["__key__"], w["start"]) for w in ds]
            self.assertEqual(sorted(ids), self.expected(W, H), readers)
        ds = ShardDataset(self.tmp, "train", 1.0, 0.5, fields=("motion", "mel", "audio"),
                          seed=2)
        for workers in (2, 3):
            ids = []
            for b in torch.utils.data.DataLoader(ds, batch_size=3, num_workers=workers):
                for i in range(len(b["__key__"])):
                    self.check_window({k: v[i] for k, v in b.items()}, W)
                ids += list(zip(b["__key__"], b["start"].tolist()))
            self.assertEqual(sorted(ids), self.expected(W, H), workers)

    def test_rank_from_the_environment_survives_spawned_workers(self):
        def ids_of(loader):
            return sorted((k, s) for b in loader for k, s in zip(b["__key__"], b["start"].tolist()))
        old = {k: os.environ.get(k) for k in ("RANK", "WORLD_SIZE")}
        try:
            got = []
            for rank in (0, 1):
                os.environ.update(RANK=str(rank), WORLD_SIZE="2")
                ds = ShardDataset(self.tmp, "train", 1.0, 0.5, fields=("motion",), seed=4)
                self.assertEqual((ds.rank, ds.world_size), (rank, 2))
                os.environ.pop("RANK")  # the workers must not need it
                mine = ids_of(torch.utils.data.DataLoader(ds, batch_size=4, num_workers=1,
                                                          multiprocessing_context="spawn"))
                inline = sorted((w["__key__"], w["start"]) for w in ds)
                self.assertEqual(mine, inline)
                got += mine
            self.assertEqual(sorted(got), self.expected(30, 15))
        finally:
            for k, v in old.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v

    def test_more_readers_than_shards_warns_and_still_covers(self):
        ids = []
        with self.assertWarnsRegex(UserWarning, "6 readers for 5 shards"):
            for r in range(6):
                ds = ShardDataset(self.tmp, "train", 1.0, 0.5, fields=("motion",),
                                  worker_id=r, num_workers=6)
                ids += [(w["__key__"], w["start"]) for w in ds]
        self.assertEqual(sorted(ids), self.expected(30, 15))

    def test_split_members_are_an_error(self):
        url = "shards/train-000-00000.tar"
        with tarfile.open(os.path.join(self.tmp, url), "w") as tar:
            add(tar, "a.json", b"{}")
            add(tar, "b.json", b"{}")
            add(tar, "a.motion.npy", npy(np.zeros((1, 38), np.float32)))
        with self.assertRaisesRegex(ValueError, "train-000-00000.tar: the members of sample a"):
            list(ikeer_data.iter_samples(os.path.join(self.tmp, url)))

    def test_pcm16_wav(self):
        x = np.array([0, 16384, -32768, 32767], np.int16)
        audio, rate = ikeer_data.decode_wav(wav(x, tag=1), "x.wav")
        self.assertEqual(rate, RATE)
        np.testing.assert_allclose(audio, x / 32768.0)
        with self.assertRaisesRegex(ValueError, "x.wav: not a RIFF"):
            ikeer_data.decode_wav(b"nope", "x.wav")

    def test_representation_round_trip(self):
        rng = np.random.default_rng(0)
        q = rng.normal(size=(200, 4))
        q /= np.linalg.norm(q, axis=1, keepdims=True)
        q[q[:, 3] < 0] *= -1
        R = ikeer_data.quat_xyzw_to_matrix(q)
        np.testing.assert_allclose(ikeer_data.matrix_to_quat_xyzw(R), q, atol=1e-12)
        r6 = ikeer_data.matrix_to_rot6d(R)
        np.testing.assert_array_equal(r6[:, :3], R[:, :, 0])
        np.testing.assert_allclose(ikeer_data.rot6d_to_matrix(r6), R, atol=1e-12)
        # A perturbed r6 still gives a proper rotation whose first column is a1's direction.
        noisy = r6 + 0.1 * rng.normal(size=r6.shape)
        Rn = ikeer_data.rot6d_to_matrix(noisy)
        np.testing.assert_allclose(Rn.transpose(0, 2, 1) @ Rn, np.broadcast_to(np.eye(3), Rn.shape),
                                   atol=1e-12)
        np.testing.assert_allclose(np.linalg.det(Rn), 1, atol=1e-12)
        np.testing.assert_allclose(
            Rn[:, :, 0], noisy[:, :3] / np.linalg.norm(noisy[:, :3], axis=1, keepdims=True))

    def test_robot_limits_from_the_projects_urdf(self):
        robot_yaml = os.path.join(SRC, "configs", "robots", "unitree_g1_29dof", "robot.yaml")
        robot = ikeer_data.RobotLimits.from_robot_yaml(robot_yaml)
        self.assertEqual(len(robot.joint_names), 29)
        self.assertEqual(robot.joint_names[0], "left_hip_pitch_joint")
        self.assertEqual(robot.joint_names[28], "right_wrist_yaw_joint")
        urdf = ET.parse(os.path.join(os.path.dirname(robot_yaml), "g1_29dof.urdf")).getroot()
        knee = [j for j in urdf.iter("joint") if j.get("name") == "left_knee_joint"][0]
        i = robot.joint_names.index("left_knee_joint")
        self.assertEqual(robot.lower[i], float(knee.find("limit").get("lower")))
        self.assertEqual(robot.velocity[i], float(knee.find("limit").get("velocity")))
        dof = np.tile((robot.lower + robot.upper) / 2, (10, 1))
        self.assertTrue(robot.check(dof, FPS)["ok"])
        dof[4, i] = robot.upper[i] + 0.05  # beyond the limit, and a jump of > 20 rad/s x 1/30
        rep = robot.check(dof, FPS)
        self.assertEqual(rep["limit_violation_frames"], 1)
        self.assertEqual(rep["worst_limit_joint"], "left_knee_joint")
        self.assertTrue(robot.check(robot.clip(dof), FPS)["limit_violation_frames"] == 0)
        dof2 = np.tile(robot.lower + 0.1, (3, 1))
        dof2[1, i] += robot.velocity[i] / FPS * 1.01
        self.assertEqual(robot.check(dof2, FPS)["velocity_violation_frames"], 2)
        with self.assertRaisesRegex(ValueError, "joint order differs"):
            robot.check_joint_order(robot.joint_names[::-1])


if __name__ == "__main__":
    unittest.main(verbosity=2)
