// Reads a run's shards the way a trainer would — Python's tarfile + numpy only (Debian's
// python3-numpy) — and checks keys, members, shapes, dtypes and that `.motion.npy` is exactly
// [rot6d(R_WR) | dof | root_pos] of the other members.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>

#include "common/run_fixture.h"
#include "common/test_util.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;

constexpr const char* kReader = R"PY(
import glob, io, json, os, sys, tarfile, wave
import numpy as np

out = sys.argv[1]
shards = sorted(glob.glob(os.path.join(out, "shards", "*.tar")))
assert shards, "no shards"
samples = {}
for path in shards:
    with tarfile.open(path) as tar:   # plain, uncompressed tar
        for m in tar.getmembers():
            assert m.isfile(), m.name
            key, ext = m.name.split(".", 1)    # WebDataset: key up to the first dot
            samples.setdefault(key, {})[ext] = tar.extractfile(m).read()

manifest = [json.loads(l) for l in open(os.path.join(out, "manifest.jsonl"))]
keys = {s["key"] for row in manifest for s in row["samples"]}
assert keys == set(samples), (sorted(keys), sorted(samples))

expected = {"motion.npy", "dof.npy", "root_pos.npy", "root_quat.npy", "contacts.npy", "mel.npy",
            "audio.wav", "json"}
for key, m in samples.items():
    assert set(m) == expected, (key, sorted(m))
    arr = {k[:-4]: np.load(io.BytesIO(v), allow_pickle=False) for k, v in m.items() if k.endswith(".npy")}
    meta = json.loads(m["json"])
    T = meta["frames"]
    assert meta["key"] == key and meta["fps"] == 30
    assert arr["motion"].shape == (T, 38) and arr["motion"].dtype == np.float32
    assert arr["dof"].shape == (T, 29) and arr["dof"].dtype == np.float32
    assert arr["root_pos"].shape == (T, 3) and arr["root_pos"].dtype == np.float32
    assert arr["root_quat"].shape == (T, 4) and arr["root_quat"].dtype == np.float32
    assert arr["contacts"].shape == (T, 2) and arr["contacts"].dtype == np.bool_
    assert arr["mel"].shape == (T, 80) and arr["mel"].dtype == np.float32
    assert len(meta["joint_names"]) == 29 and meta["joint_names"][0] == "left_hip_pitch_joint"
    assert meta["root_quat_order"] == "xyzw"
    assert len(meta["source"]["motion_sha256"]) == 64
    # motion = [first two columns of R(root_quat) | dof | root_pos]
    x, y, z, w = [arr["root_quat"][:, i].astype(np.float64) for i in range(4)]
    assert np.allclose(x*x + y*y + z*z + w*w, 1, atol=1e-5)
    assert (w >= 0).all()
    R = np.stack([
        np.stack([1-2*(y*y+z*z), 2*(x*y-z*w),   2*(x*z+y*w)], -1),
        np.stack([2*(x*y+z*w),   1-2*(x*x+z*z), 2*(y*z-x*w)], -1),
        np.stack([2*(x*z-y*w),   2*(y*z+x*w),   1-2*(x*x+y*y)], -1)], 1)   # (T, 3, 3)
    r6 = np.concatenate([R[:, :, 0], R[:, :, 1]], axis=1)
    assert np.allclose(arr["motion"][:, :6], r6, atol=1e-5), np.abs(arr["motion"][:, :6] - r6).max()
    assert np.array_equal(arr["motion"][:, 6:35], arr["dof"])
    assert np.array_equal(arr["motion"][:, 35:38], arr["root_pos"])
    assert np.isfinite(arr["motion"]).all() and np.isfinite(arr["mel"]).all()
    # The audio span: 32-bit float (format tag 3) mono 16 kHz, T/30 s long (to the sample).
    wav = m["audio.wav"]
    assert wav[:4] == b"RIFF" and wav[8:12] == b"WAVE"
    pos, fmt, data = 12, None, None
    while pos + 8 <= len(wav):
        cid, size = wav[pos:pos+4], int.from_bytes(wav[pos+4:pos+8], "little")
        if cid == b"fmt ": fmt = wav[pos+8:pos+8+size]
        if cid == b"data": data = wav[pos+8:pos+8+size]
        pos += 8 + size + (size & 1)
    tag, ch, rate = int.from_bytes(fmt[0:2], "little"), int.from_bytes(fmt[2:4], "little"), int.from_bytes(fmt[4:8], "little")
    bits = int.from_bytes(fmt[14:16], "little")
    assert (tag, ch, rate, bits) == (3, 1, 16000, 32), (tag, ch, rate, bits)
    assert len(data) // 4 == round(T * 16000 / 30), (len(data) // 4, T)

# The GMR-compatible export, when asked for.
if len(sys.argv) > 2 and sys.argv[2] == "gmr":
    for key, m in samples.items():
        g = np.load(os.path.join(out, "gmr", key + ".npz"), allow_pickle=False)
        assert set(g.files) == {"fps", "root_pos", "root_rot", "dof_pos", "dof_names",
                                "link_body_list", "local_body_pos"}, g.files
        dof = np.load(io.BytesIO(m["dof.npy"]))
        quat = np.load(io.BytesIO(m["root_quat.npy"]))
        T = dof.shape[0]
        assert float(g["fps"]) == 30.0
        assert g["dof_pos"].shape == (T, 29) and np.allclose(g["dof_pos"], dof, atol=1e-6)
        assert np.allclose(g["root_rot"], quat, atol=1e-6)       # both (x, y, z, w)
        assert list(g["dof_names"]) == json.loads(m["json"])["joint_names"]
        bodies = list(g["link_body_list"])
        assert bodies[0] == "pelvis" and len(bodies) == 30, bodies
        lbp = g["local_body_pos"]
        assert lbp.shape == (T, 30, 3)
        assert np.abs(lbp[:, 0]).max() < 1e-12              # the root at its own origin
        # Rigid links: every body's distance to the root-adjacent hips is constant in time for
        # bodies on the same rigid piece; here simply: hip pitch bodies are fixed in the pelvis.
        for b in ("left_hip_pitch_link", "right_hip_pitch_link", "waist_yaw_link"):
            i = bodies.index(b)
            assert np.ptp(lbp[:, i], axis=0).max() < 1e-9, b
    print("GMR OK")
print("OK", len(samples))
)PY";

TEST(PythonReader, ReadsShardsWithTarfileAndNumpyOnly) {
  ScratchDir dir("pyreader");
  const fs::path corpus = DemoCorpus(6, 6, 5);
  const fs::path job = WriteTestJob(dir.path(), corpus, DefaultTestStages());
  CommandResult r = RunIkeer("run " + job.string() + " --out " + (dir / "out").string());
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  CommandResult py = RunPython(kReader, (dir / "out").string());
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_THAT(py.output, ::testing::HasSubstr("OK"));
}

TEST(PythonReader, GmrExportMatchesTheShards) {
  ScratchDir dir("pyreader-gmr");
  const fs::path corpus = DemoCorpus(6, 6, 5);
  const fs::path job = WriteTestJob(dir.path(), corpus, DefaultTestStages());
  CommandResult r = RunIkeer("run " + job.string() + " --out " + (dir / "out").string() +
                             " --set output.gmr_export=true");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  CommandResult py = RunPython(kReader, (dir / "out").string() + " gmr");
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_THAT(py.output, ::testing::HasSubstr("GMR OK"));
}

}  // namespace
}  // namespace ikeer::testing
