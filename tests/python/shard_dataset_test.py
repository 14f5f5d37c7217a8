"""ikeer_data.ShardDataset on a real run's shards (the fixture: configs/demo.yaml on a short demo
corpus, tests/python/make_fixture.py).

The oracle is the shards read here independently, with tarfile + numpy and this file's own WAV
parser and log-mel (the README's recipe), never through ikeer_data:
  - every window of the split exactly once per epoch with 1, 2 and 3 DataLoader workers, and
    over 2 ranks x 2 workers;
  - the same seed and epoch give the same windows in the same order; another epoch or seed a
    different order of the same windows;
  - a window is rows [s, s + W) of one sample (never across its end), its mel and motion are the
    same rows of the members, its audio the span the README defines, and the mel recomputed from
    that audio matches the window's mel frame by frame;
  - a trimmed sequence's pieces are separate samples and no window covers a cut frame;
  - corpus statistics equal numpy's over every frame, and come from the cache the second time;
  - plain-numpy iteration (torch hidden) splits the shards the same way;
  - bad input (no such split, a damaged shard, a wrong sample count) names the file.

    shard_dataset_test.py FIXTURE_DIR      (run by ctest; needs python3-numpy, python3-torch)
"""

import collections
import io
import json
import os
import shutil
import subprocess
import sys
import tarfile
import tempfile
import unittest

import numpy as np

FIXTURE = None  # set in main
RUN = None
SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(SRC, "python"))

import ikeer_data  # noqa: E402
from ikeer_data import ShardDataset  # noqa: E402

import torch  # noqa: E402
from torch.utils.data import DataLoader  # noqa: E402

WINDOW_S, HOP_S = 2.0, 0.5  # 60 and 15 frames at 30 fps
RATE = 16000


# ---- independent reading of the shards ------------------------------------------------------

def read_wav_float32(data):
    assert data[:4] == b"RIFF" and data[8:12] == b"WAVE"
    pos, fmt, payload = 12, None, None
    while pos + 8 <= len(data):
        cid, size = data[pos:pos + 4], int.from_bytes(data[pos + 4:pos + 8], "little")
        if cid == b"fmt ":
            fmt = data[pos + 8:pos + 8 + size]
        if cid == b"data":
            payload = data[pos + 8:pos + 8 + size]
        pos += 8 + size + (size & 1)
    assert int.from_bytes(fmt[0:2], "little") == 3 and int.from_bytes(fmt[14:16], "little") == 32
    assert int.from_bytes(fmt[4:8], "little") == RATE
    return np.frombuffer(payload, dtype="<f4")


def read_split(split="train"):
    """{key: {"meta", "motion", "mel", ..., "audio", "shard"}} of every sample of the split."""
    index = load_json(os.path.join(RUN, f"{split}.index.json"))
    samples = {}
    for entry in index["shardlist"]:
        path = os.path.join(RUN, entry["url"])
        n = 0
        with tarfile.open(path) as tar:
            for m in tar.getmembers():
                key, ext = m.name.split(".", 1)
                data = tar.extractfile(m).read()
                s = samples.setdefault(key, {"shard": entry["url"]})
                if ext == "json":
                    s["meta"] = json.loads(data)
                    n += 1
                elif ext.endswith(".npy"):
                    s[ext[:-4]] = np.load(io.BytesIO(data), allow_pickle=False)
                elif ext == "audio.wav":
                    s["audio"] = read_wav_float32(data)
        assert n == entry["nsamples"], (path, n, entry["nsamples"])
    return samples


def load_json(path):
    with open(path) as f:
        return json.load(f)


def write_json(path, doc):
    with open(path, "w") as f:
        json.dump(doc, f)


def read_lines(path):
    with open(path) as f:
        return [json.loads(line) for line in f]


def llround(x):
    return int(np.floor(x + 0.5))


def expected_windows(samples, window_s=WINDOW_S, hop_s=HOP_S):
    out = []
    for key, s in samples.items():
        fps, T = s["meta"]["fps"], s["meta"]["frames"]
        W, H = llround(window_s * fps), llround(hop_s * fps)
        out += [(key, st) for st in range(0, T - W + 1, H)]
    return out


# The README's log-mel, written from its text: 16 kHz, n_fft 1024, periodic Hann, power
# spectrum, 80 Slaney-scale bands 0-8000 Hz with Slaney area normalisation, log(mel + 1e-6).
def hz_to_mel_slaney(f):
    f = np.asarray(f, dtype=np.float64)
    lin = f / (200.0 / 3)
    logstep = np.log(6.4) / 27.0
    return np.where(f >= 1000, 15 + np.log(np.maximum(f, 1e-9) / 1000) / logstep, lin)


def mel_to_hz_slaney(m):
    m = np.asarray(m, dtype=np.float64)
    logstep = np.log(6.4) / 27.0
    return np.where(m >= 15, 1000 * np.exp(logstep * (m - 15)), m * 200.0 / 3)


def mel_filterbank(n_fft=1024, n_mels=80, rate=RATE, fmin=0.0, fmax=8000.0):
    freqs = np.arange(n_fft // 2 + 1) * rate / n_fft
    edges = mel_to_hz_slaney(np.linspace(hz_to_mel_slaney(fmin), hz_to_mel_slaney(fmax),
                                         n_mels + 2))
    fb = np.zeros((n_mels, len(freqs)))
    for i in range(n_mels):
        lo, c, hi = edges[i], edges[i + 1], edges[i + 2]
        up = (freqs - lo) / (c - lo)
        down = (hi - freqs) / (hi - c)
        fb[i] = np.maximum(0, np.minimum(up, down)) * (2.0 / (hi - lo))
    return fb


def log_mel_at(audio, centres, n_fft=1024):
    window = 0.5 - 0.5 * np.cos(2 * np.pi * np.arange(n_fft) / n_fft)  # periodic Hann
    fb = mel_filterbank(n_fft)
    frames = np.stack([audio[c - n_fft // 2:c + n_fft // 2] * window for c in centres])
    power = np.abs(np.fft.rfft(frames, axis=1)) ** 2
    return np.log(power @ fb.T + 1e-6)


# ---- helpers --------------------------------------------------------------------------------

def window_ids(loader):
    ids = []
    for batch in loader:
        ids += list(zip(batch["__key__"], [int(s) for s in batch["start"]]))
    return ids


class ShardDatasetTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.samples = read_split("train")
        cls.expected = expected_windows(cls.samples)
        assert len(cls.expected) > 50, len(cls.expected)

    def dataset(self, **kw):
        args = dict(window_s=WINDOW_S, hop_s=HOP_S, fields=("motion", "mel"), shuffle=True,
                    seed=5, shuffle_buffer=64)
        args.update(kw)
        return ShardDataset(RUN, "train", **args)

    def test_is_a_torch_iterable_dataset(self):
        self.assertTrue(ikeer_data.HAVE_TORCH)
        self.assertIsInstance(self.dataset(), torch.utils.data.IterableDataset)

    def test_every_window_once_per_epoch_with_1_2_3_workers(self):
        n_shards = len(load_json(os.path.join(RUN, "train.index.json"))["shardlist"])
        self.assertGreaterEqual(n_shards, 3)
        for workers in (0, 1, 2, 3):
            for epoch in (0, 1):
                ds = self.dataset()
                ds.set_epoch(epoch)
                ids = window_ids(DataLoader(ds, batch_size=7, num_workers=workers))
                dup = [k for k, c in collections.Counter(ids).items() if c > 1]
                self.assertEqual(dup, [], f"{workers} workers: windows seen twice")
                self.assertEqual(sorted(ids), sorted(self.expected), f"{workers} workers")
        self.assertEqual(self.dataset().num_windows(), len(self.expected))

    def test_every_window_once_over_two_ranks_of_two_workers(self):
        ids = []
        for rank in (0, 1):
            ds = self.dataset(rank=rank, world_size=2)
            ids += window_ids(DataLoader(ds, batch_size=5, num_workers=2))
        self.assertEqual(sorted(ids), sorted(self.expected))
        # Ranks read disjoint shards.
        a = {self.samples[k]["shard"] for k, _ in window_ids(
            DataLoader(self.dataset(rank=0, world_size=2), batch_size=5))}
        b = {self.samples[k]["shard"] for k, _ in window_ids(
            DataLoader(self.dataset(rank=1, world_size=2), batch_size=5))}
        self.assertEqual(a & b, set())

    def test_deterministic_for_a_seed(self):
        def run(seed, epoch, workers=2):
            ds = self.dataset(seed=seed, fields=("motion", "mel", "audio"))
            ds.set_epoch(epoch)
            ids, arrays = [], []
            for b in DataLoader(ds, batch_size=4, num_workers=workers):
                ids += list(zip(b["__key__"], [int(s) for s in b["start"]]))
                arrays.append(torch.cat([b["motion"].flatten(), b["mel"].flatten(),
                                         b["audio"].flatten()]))
            return ids, torch.cat(arrays)
        ids_a, arr_a = run(5, 3)
        ids_b, arr_b = run(5, 3)
        self.assertEqual(ids_a, ids_b)
        self.assertTrue(torch.equal(arr_a, arr_b))
        ids_e, _ = run(5, 4)
        ids_s, _ = run(6, 3)
        self.assertNotEqual(ids_a, ids_e)
        self.assertNotEqual(ids_a, ids_s)
        self.assertEqual(sorted(ids_a), sorted(ids_e))
        self.assertEqual(sorted(ids_a), sorted(ids_s))
        # Shuffled at all: not the file order.
        self.assertNotEqual(ids_a, window_ids(DataLoader(self.dataset(shuffle=False),
                                                         batch_size=4)))
        # Not shuffled: the file order, sample by sample.
        self.assertEqual(window_ids(DataLoader(self.dataset(shuffle=False), batch_size=4)),
                         self.expected)

    def test_windows_are_rows_of_one_sample_and_aligned(self):
        ds = self.dataset(fields=("motion", "dof", "root_pos", "root_quat", "contacts", "mel",
                                  "audio"), seed=9)
        fb_checked = 0
        for w in ds:
            s = self.samples[w["__key__"]]
            meta, st = s["meta"], w["start"]
            W = llround(WINDOW_S * meta["fps"])
            self.assertLessEqual(st + W, meta["frames"], "window crosses the sample's end")
            self.assertEqual(w["frame_offset"], meta["frame_offset"] + st)
            for f in ("motion", "dof", "root_pos", "root_quat", "contacts", "mel"):
                self.assertEqual(w[f].shape, (W,) + s[f].shape[1:], f)
                self.assertEqual(w[f].dtype, s[f].dtype, f)
                np.testing.assert_array_equal(w[f], s[f][st:st + W], err_msg=f)
            # motion = [r6 | dof | root_pos] row by row: the members agree frame for frame.
            np.testing.assert_array_equal(w["motion"][:, 6:35], w["dof"])
            np.testing.assert_array_equal(w["motion"][:, 35:38], w["root_pos"])
            # Audio: from round((F + s) * 16000 / fps) - round(F * 16000 / fps), fixed length.
            F, fps = meta["frame_offset"], meta["fps"]
            a0 = llround((F + st) * RATE / fps) - llround(F * RATE / fps)
            L = llround(W * RATE / fps)
            ref = np.zeros(L, np.float32)
            piece = s["audio"][a0:a0 + L]
            ref[:len(piece)] = piece
            np.testing.assert_array_equal(w["audio"], ref)
            # The mel frames are the audio's: recompute frames whose STFT window lies in the
            # span, centred on round((F + s + j) * 16000 / fps) (relative to the span's start).
            if fb_checked < 12 and np.abs(ref).max() > 1e-3:
                centres = [llround((F + st + j) * RATE / fps) - llround((F + st) * RATE / fps)
                           for j in range(W)]
                inner = [j for j, c in enumerate(centres) if c - 512 >= 0 and c + 512 <= L]
                mine = log_mel_at(w["audio"].astype(np.float64), [centres[j] for j in inner])
                theirs = w["mel"][inner].astype(np.float64)
                loud = mine > np.log(1e-6) + 8  # where the power is well above the floor
                self.assertGreater(loud.sum(), 500)
                err = np.abs(mine - theirs)[loud]
                self.assertLess(err.max(), 1e-4, f"{w['__key__']}@{st}: mel vs audio")
                # ... and a one-frame shift would not match.
                shifted = np.abs(log_mel_at(w["audio"].astype(np.float64),
                                            [centres[j] + 533 for j in inner[:-2]]) -
                                 theirs[:-2])[loud[:-2]]
                self.assertGreater(np.median(shifted), 20 * np.median(err) + 1e-3)
                fb_checked += 1
        self.assertGreaterEqual(fb_checked, 6)

    def test_trimmed_pieces_are_separate_samples(self):
        manifest = read_lines(os.path.join(RUN, "manifest.jsonl"))
        pieces = collections.defaultdict(list)
        for row in manifest:
            if "trim" in row and row["split"] == "train":
                for smp in row["samples"]:
                    pieces[row["id"]].append(smp)
        self.assertTrue(pieces, "the fixture has no trimmed train sequence")
        ds = self.dataset(fields=("motion",), shuffle=False)
        windows = list(ds)
        by_key = collections.defaultdict(list)
        for w in windows:
            by_key[w["__key__"]].append(w)
        for seq_id, smps in pieces.items():
            report = load_json(os.path.join(RUN, "reports", f"{seq_id}.json"))
            removed = [r for c in report["trim"]["cuts"] for r in c["removed_frames"]]
            self.assertTrue(removed, seq_id)
            for smp in smps:
                key = smp["key"]
                self.assertRegex(key, "^" + seq_id + r"_part\d\d$")
                self.assertIn(key, self.samples)  # its own sample in the shards
                meta = self.samples[key]["meta"]
                self.assertEqual(meta["frame_offset"], smp["frame_offset"])
                self.assertIn("trim", meta)
                for w in by_key[key]:
                    lo, hi = w["frame_offset"], w["frame_offset"] + 60
                    self.assertGreaterEqual(lo, smp["frame_offset"])
                    self.assertLessEqual(hi, smp["frame_offset"] + smp["frames"])
                    for a, b in removed:
                        self.assertTrue(hi <= a or lo >= b, f"{key}: window covers a cut")
            self.assertNotIn(seq_id, by_key, "a trimmed sequence also as a whole sample")

    def test_short_sample_gives_no_window_and_long_window(self):
        longest = max(s["meta"]["frames"] for s in self.samples.values())
        ds = self.dataset(window_s=(longest + 1) / 30.0, fields=("motion",))
        self.assertEqual(list(ds), [])
        self.assertEqual(ds.num_windows(), 0)

    def test_corpus_stats_match_numpy_and_are_cached(self):
        tmp = tempfile.mkdtemp(prefix="ikeer-stats-")
        try:
            run = os.path.join(tmp, "run")
            os.makedirs(run)
            shutil.copytree(os.path.join(RUN, "shards"), os.path.join(run, "shards"))
            shutil.copy(os.path.join(RUN, "train.index.json"), run)
            allm = np.concatenate([s["motion"] for s in self.samples.values()]).astype(np.float64)
            allmel = np.concatenate([s["mel"] for s in self.samples.values()]).astype(np.float64)
            st = ikeer_data.corpus_stats(run, "train", ("motion", "mel"))
            self.assertEqual(st["motion"]["frames"], allm.shape[0])
            np.testing.assert_allclose(st["motion"]["mean"], allm.mean(0), rtol=1e-10, atol=1e-12)
            np.testing.assert_allclose(st["motion"]["std"], allm.std(0), rtol=1e-8, atol=1e-12)
            np.testing.assert_allclose(st["mel"]["mean"], allmel.mean(0), rtol=1e-10)
            np.testing.assert_allclose(st["mel"]["std"], allmel.std(0), rtol=1e-8)
            cache = os.path.join(run, "cache", "ikeer_data", "stats-train.json")
            self.assertTrue(os.path.isfile(cache))
            # Second call: from the cache (a poisoned compute would show).
            real = ikeer_data.stats.compute_stats
            ikeer_data.stats.compute_stats = lambda *a, **k: self.fail("recomputed")
            try:
                again = ikeer_data.corpus_stats(run, "train", ("motion", "mel"))
            finally:
                ikeer_data.stats.compute_stats = real
            np.testing.assert_array_equal(again["motion"]["std"], st["motion"]["std"])
            # A changed shard invalidates it.
            shard = load_json(os.path.join(run, "train.index.json"))["shardlist"][0]["url"]
            os.utime(os.path.join(run, shard), ns=(1, 1))
            calls = []
            ikeer_data.stats.compute_stats = lambda r, s, f: calls.append(list(f)) or real(r, s, f)
            try:
                ikeer_data.corpus_stats(run, "train", ("motion", "mel"))
                # A new field is computed alone and joins the same cache.
                dof = ikeer_data.corpus_stats(run, "train", ("dof", "motion"))
                ikeer_data.corpus_stats(run, "train", ("mel", "dof"))
            finally:
                ikeer_data.stats.compute_stats = real
            self.assertEqual(calls, [["motion", "mel"], ["dof"]])
            np.testing.assert_allclose(dof["dof"]["std"], allm[:, 6:35].std(0), rtol=1e-8)
            # The command line prints the same numbers.
            out = subprocess.run([sys.executable, "-m", "ikeer_data", "stats", run],
                                 env=dict(os.environ, PYTHONPATH=os.path.join(SRC, "python")),
                                 capture_output=True, text=True, check=True).stdout
            np.testing.assert_allclose(json.loads(out)["motion"]["mean"], allm.mean(0),
                                       rtol=1e-10, atol=1e-12)
        finally:
            shutil.rmtree(tmp)

    def test_numpy_only_iteration(self):
        code = r"""
import sys, json
sys.path.insert(0, sys.argv[2])
import ikeer_data
assert not ikeer_data.HAVE_TORCH and "torch" not in sys.modules
ids = []
for r in range(3):
    ds = ikeer_data.ShardDataset(sys.argv[1], "train", 2.0, 0.5, fields=("motion", "mel"),
                                 seed=1, worker_id=r, num_workers=3)
    for b in ikeer_data.batches(ds, 8):
        assert b["motion"].shape[1:] == (60, 38) and b["mel"].shape[1:] == (60, 80)
        ids += [[k, int(s)] for k, s in zip(b["__key__"], b["start"])]
print(json.dumps(ids))
"""
        out = subprocess.run([sys.executable, "-c", code, RUN, os.path.join(SRC, "python")],
                             env=dict(os.environ, IKEER_DATA_NO_TORCH="1"),
                             capture_output=True, text=True)
        self.assertEqual(out.returncode, 0, out.stderr)
        ids = [tuple(x) for x in json.loads(out.stdout)]
        self.assertEqual(sorted(ids), sorted(self.expected))

    def test_webdataset_conventions(self):
        # Keys end at the first dot of the file name; fields keep the rest; members of a sample
        # are consecutive; .npy decodes without pickles.
        self.assertEqual(ikeer_data.split_member_name("a/b.c/k1.motion.npy"),
                         ("a/b.c/k1", "motion.npy"))
        shard = os.path.join(RUN, load_json(os.path.join(RUN, "train.index.json"))
                             ["shardlist"][0]["url"])
        got = list(ikeer_data.iter_samples(shard))
        with tarfile.open(shard) as tar:
            names = tar.getnames()
        keys = list(dict.fromkeys(n.split(".", 1)[0] for n in names))
        self.assertEqual([s["__key__"] for s in got], keys)
        for s in got:
            self.assertEqual(set(s) - {"__key__", "__url__"},
                             {"motion.npy", "dof.npy", "root_pos.npy", "root_quat.npy",
                              "contacts.npy", "mel.npy", "audio.wav", "json"})
            np.testing.assert_array_equal(s["motion.npy"], self.samples[s["__key__"]]["motion"])

    def test_bad_input_names_the_file(self):
        with self.assertRaisesRegex(FileNotFoundError, r"nope\.index\.json.*available: .*train"):
            ShardDataset(RUN, "nope")
        with self.assertRaisesRegex(ValueError, "unknown"):
            ShardDataset(RUN, "train", fields=("motion", "velocity"))
        tmp = tempfile.mkdtemp(prefix="ikeer-bad-")
        try:
            index = load_json(os.path.join(RUN, "train.index.json"))
            first = index["shardlist"][0]
            os.makedirs(os.path.join(tmp, "shards"))
            with open(os.path.join(RUN, first["url"]), "rb") as f:
                data = f.read()
            with open(os.path.join(tmp, first["url"]), "wb") as f:
                f.write(data[:len(data) // 3])
            write_json(os.path.join(tmp, "train.index.json"), {**index, "shardlist": [first]})
            with self.assertRaisesRegex(ValueError, first["url"].split("/")[-1]):
                list(ShardDataset(tmp, "train", fields=("motion",), shuffle=False))
            with open(os.path.join(tmp, first["url"]), "wb") as f:
                f.write(data)
            write_json(os.path.join(tmp, "train.index.json"),
                       {**index, "shardlist": [{**first, "nsamples": first["nsamples"] + 1}]})
            with self.assertRaisesRegex(ValueError, "the index .* says"):
                list(ShardDataset(tmp, "train", fields=("motion",), shuffle=False))
            with open(os.path.join(tmp, "train.index.json"), "w") as f:
                f.write("{not json")
            with self.assertRaisesRegex(ValueError, "train.index.json: not a JSON"):
                ShardDataset(tmp, "train")
        finally:
            shutil.rmtree(tmp)

    def test_pip_installs_the_package(self):
        tmp = tempfile.mkdtemp(prefix="ikeer-pip-")
        try:
            src = os.path.join(tmp, "src")
            shutil.copytree(os.path.join(SRC, "python"), src,
                            ignore=shutil.ignore_patterns("__pycache__", "*.egg-info", "build"))
            r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-index",
                                "--no-deps", "--no-build-isolation", "--target",
                                os.path.join(tmp, "site"), src], capture_output=True, text=True)
            self.assertEqual(r.returncode, 0, r.stdout + r.stderr)
            r = subprocess.run([sys.executable, "-c",
                                "import ikeer_data, sys; print(ikeer_data.__file__)"],
                               env=dict(os.environ, PYTHONPATH=os.path.join(tmp, "site")),
                               capture_output=True, text=True, cwd=tmp)
            self.assertEqual(r.returncode, 0, r.stderr)
            self.assertTrue(r.stdout.strip().startswith(os.path.join(tmp, "site")), r.stdout)
        finally:
            shutil.rmtree(tmp)


if __name__ == "__main__":
    FIXTURE = sys.argv.pop(1)
    RUN = os.path.join(FIXTURE, "run")
    unittest.main(verbosity=2)
