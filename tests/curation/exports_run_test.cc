// The exports for tracking-policy trainers on a whole run (curation/exports/): GMR's pickle, the
// retargeted CSV and the mjlab / BeyondMimic tracking npz of every kept sample, read back by
// Python -- CPython's `pickle.load` (numpy classes only), `np.loadtxt`, `np.arange` /
// `np.gradient` and a numpy forward kinematics written here from the URDF's XML; resume and
// thread count give the same files; the config hash. The units: exports_test.cc.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "common/g1_fixture.h"
#include "common/run_fixture.h"
#include "common/test_util.h"
#include "curation/core/stage.h"
#include "curation/core/stage_registry.h"
#include "curation/job_config.h"
#include "io/error.h"
#include "retarget/robot_description.h"

namespace ikeer::testing {
namespace {

namespace fs = std::filesystem;

// ---- a whole run: every export read back by Python --------------------------------------

constexpr const char* kExportsReader = R"PY(
import glob, io, json, os, pickle, pickletools, sys, tarfile
import xml.etree.ElementTree as ET
import numpy as np

out, urdf_path, mjcf_path = sys.argv[1], sys.argv[2], (sys.argv[3] if len(sys.argv) > 3 else "")

# --- numpy forward kinematics straight from the URDF's XML (an oracle independent of ikeer) ---
def rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy*cp, cy*sp*sr - sy*cr, cy*sp*cr + sy*sr],
                     [sy*cp, sy*sp*sr + cy*cr, sy*sp*cr - cy*sr],
                     [-sp, cp*sr, cp*cr]])
def rodrigues(axis, angle):  # (N,) angles -> (N,3,3)
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    s, c = np.sin(angle)[:, None, None], np.cos(angle)[:, None, None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)
robot = ET.parse(urdf_path).getroot()
joints = []
for j in robot.findall("joint"):
    o = j.find("origin")
    xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
    r_p_y = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
    ax = j.find("axis")
    joints.append(dict(name=j.get("name"), type=j.get("type"), parent=j.find("parent").get("link"),
                       child=j.find("child").get("link"), xyz=np.array(xyz), R=rpy(*r_p_y),
                       axis=[float(v) for v in (ax.get("xyz") if ax is not None else "1 0 0").split()]))
children = {j["child"] for j in joints}
root = [l.get("name") for l in robot.findall("link") if l.get("name") not in children][0]
def quat_wxyz_to_R(q):
    w, x, y, z = q[:, 0], q[:, 1], q[:, 2], q[:, 3]
    return np.stack([np.stack([1-2*(y*y+z*z), 2*(x*y-w*z), 2*(x*z+w*y)], -1),
                     np.stack([2*(x*y+w*z), 1-2*(x*x+z*z), 2*(y*z-w*x)], -1),
                     np.stack([2*(x*z-w*y), 2*(y*z+w*x), 1-2*(x*x+y*y)], -1)], 1)
def fk(p_WR, R_WR, q_by_name):  # -> {link: (p (N,3), R (N,3,3))}
    X = {root: (p_WR, R_WR)}
    pending = list(joints)
    while pending:
        for j in list(pending):
            if j["parent"] not in X: continue
            p, R = X[j["parent"]]
            Rj = R @ j["R"]
            pj = p + np.einsum("nij,j->ni", R, j["xyz"])
            if j["type"] in ("revolute", "continuous"):
                Rj = Rj @ rodrigues(j["axis"], q_by_name[j["name"]])
            X[j["child"]] = (pj, Rj)
            pending.remove(j)
    return X
def same_rotation(qa, qb, tol):  # quaternions up to sign
    return np.abs(np.abs(np.sum(qa * qb, -1)) - 1).max() < tol

# --- the run's samples and listings ---
samples = {}
for path in sorted(glob.glob(os.path.join(out, "shards", "*.tar"))):
    with tarfile.open(path) as tar:
        for m in tar.getmembers():
            key, ext = m.name.split(".", 1)
            samples.setdefault(key, {})[ext] = tar.extractfile(m).read()
manifest = [json.loads(l) for l in open(os.path.join(out, "manifest.jsonl"))]
entries = {s["key"]: s for row in manifest for s in row["samples"]}
assert set(entries) == set(samples) and samples
formats = {"gmr_pkl": ".pkl", "csv": ".csv", "tracking_npz": ".npz"}
for d in formats:
    files = os.listdir(os.path.join(out, "exports", d))
    assert sorted(files) == sorted(k + formats[d] for k in samples), (d, files)  # no temporaries

ALLOWED = {("numpy.core.multiarray", "_reconstruct"), ("numpy", "ndarray"), ("numpy", "dtype")}
class OnlyNumpy(pickle.Unpickler):
    def find_class(self, module, name):
        assert (module, name) in ALLOWED, (module, name)
        return super().find_class(module, name)

worst_fd, worst_fd_w, fastest = 0.0, 0.0, 0.0
for key, m in samples.items():
    meta = json.loads(m["json"])
    T, fps = meta["frames"], meta["fps"]
    sdk = meta["joint_names"]
    dof = np.load(io.BytesIO(m["dof.npy"]))
    root_pos = np.load(io.BytesIO(m["root_pos.npy"]))
    root_quat = np.load(io.BytesIO(m["root_quat.npy"]))
    e = entries[key]["exports"]
    assert e == {"gmr_pkl": "exports/gmr_pkl/%s.pkl" % key, "csv": "exports/csv/%s.csv" % key,
                 "tracking_npz": "exports/tracking_npz/%s.npz" % key}, e

    # GMR pickle: plain pickle.load, numpy classes only.
    raw = open(os.path.join(out, e["gmr_pkl"]), "rb").read()
    g = OnlyNumpy(io.BytesIO(raw)).load()
    assert g.keys() == pickle.loads(raw).keys()
    pickletools.dis(raw, out=io.StringIO())
    assert list(g) == ["fps", "root_pos", "root_rot", "dof_pos", "local_body_pos", "link_body_list"]
    assert type(g["fps"]) is int and g["fps"] == 30
    bodies = g["link_body_list"]
    assert type(bodies) is list and all(type(b) is str for b in bodies) and bodies[0] == "pelvis"
    B = len(bodies)
    for k, shape in (("root_pos", (T, 3)), ("root_rot", (T, 4)), ("dof_pos", (T, 29)),
                     ("local_body_pos", (T, B, 3))):
        a = g[k]
        assert type(a) is np.ndarray and a.dtype == np.float64 and a.shape == shape, (k, a.shape)
        assert a.flags.writeable and a.flags.c_contiguous
    assert np.allclose(g["root_pos"], root_pos, atol=1e-6)
    assert np.allclose(g["root_rot"], root_quat, atol=1e-6)      # both (x, y, z, w)
    assert (g["root_rot"][:, 3] >= 0).all()

    # Tracking npz: keys, dtypes, shapes.
    t = np.load(os.path.join(out, e["tracking_npz"]))            # allow_pickle=False
    assert set(t.files) == {"fps", "joint_pos", "joint_vel", "body_pos_w", "body_quat_w",
                            "body_lin_vel_w", "body_ang_vel_w", "joint_names", "body_names"}, t.files
    assert t["fps"].shape == (1,) and t["fps"].dtype == np.float64 and t["fps"][0] == 50.0
    names, tbodies = list(t["joint_names"]), list(t["body_names"])
    assert tbodies == bodies
    if mjcf_path:  # the joint and body axes are the MJCF's (mjlab's G1) order
        world = ET.parse(mjcf_path).getroot().find("worldbody")
        assert tbodies == [b.get("name") for b in world.iter("body")]
        assert names == [j.get("name") for j in world.iter("joint") if j.get("type") != "free"]
    col = [sdk.index(n) for n in names]                          # model order -> SDK column
    assert np.allclose(g["dof_pos"], dof[:, col], atol=1e-6)     # pickle: model order
    dt = 1.0 / 50
    N = len(np.arange(0, (T - 1) * (1.0 / fps), dt))             # csv_to_npz's frame count
    for k, shape in (("joint_pos", (N, 29)), ("joint_vel", (N, 29)), ("body_pos_w", (N, B, 3)),
                     ("body_quat_w", (N, B, 4)), ("body_lin_vel_w", (N, B, 3)),
                     ("body_ang_vel_w", (N, B, 3))):
        assert t[k].dtype == np.float32 and t[k].shape == shape, (k, t[k].dtype, t[k].shape)

    # CSV: no header, [root_pos | root_quat xyzw | dof (SDK order)], exact doubles.
    c = np.loadtxt(os.path.join(out, e["csv"]), delimiter=",")
    assert c.shape == (T, 7 + 29), c.shape
    assert np.array_equal(c[:, 0:3], g["root_pos"]) and np.array_equal(c[:, 3:7], g["root_rot"])
    assert np.array_equal(c[:, 7:][:, col], g["dof_pos"])
    assert np.allclose(c[:, 7:], dof, atol=1e-6) and np.allclose(c[:, 3:7], root_quat, atol=1e-6)

    # local_body_pos = R_WRᵀ (p_WB − p_WR), from the numpy FK of the source frames.
    qn = {n: g["dof_pos"][:, i] for i, n in enumerate(names)}
    R_src = quat_wxyz_to_R(c[:, [6, 3, 4, 5]])
    Xs = fk(c[:, :3], R_src, qn)
    for i, b in enumerate(bodies):
        want = np.einsum("nji,nj->ni", R_src, Xs[b][0] - c[:, :3])
        assert np.abs(g["local_body_pos"][:, i] - want).max() < 1e-9, b

    # csv_to_npz's resampling of that CSV, redone in numpy: lerp, slerp (short arc).
    dur = (T - 1) * (1.0 / fps)
    x = np.arange(0, dur, dt) / dur * (T - 1)
    i0 = np.floor(x).astype(int); i1 = np.minimum(i0 + 1, T - 1); bl = (x - i0)[:, None]
    pos = c[i0, :3] * (1 - bl) + c[i1, :3] * bl
    jp = c[i0, 7:] * (1 - bl) + c[i1, 7:] * bl
    qa, qb = c[i0][:, [6, 3, 4, 5]], c[i1][:, [6, 3, 4, 5]]
    d = np.sum(qa * qb, -1); qb = np.where(d[:, None] < 0, -qb, qb); d = np.abs(d)
    th = np.arccos(np.clip(d, -1, 1)); st = np.sin(th)
    wa = np.where(st > 1e-9, np.sin((1 - bl[:, 0]) * th) / np.where(st > 1e-9, st, 1), 1 - bl[:, 0])
    wb = np.where(st > 1e-9, np.sin(bl[:, 0] * th) / np.where(st > 1e-9, st, 1), bl[:, 0])
    quat = wa[:, None] * qa + wb[:, None] * qb
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    assert np.allclose(t["joint_pos"], jp[:, col], atol=1e-5)
    assert np.allclose(t["joint_vel"], np.gradient(jp, dt, axis=0)[:, col], atol=1e-3, rtol=1e-5)
    assert np.allclose(t["body_pos_w"][:, 0], pos, atol=1e-5)
    assert same_rotation(t["body_quat_w"][:, 0].astype(float), quat, 1e-6)   # (w, x, y, z)
    assert (t["body_quat_w"][..., 0] >= 0).all()
    assert np.allclose(t["body_lin_vel_w"][:, 0], np.gradient(pos, dt, axis=0), atol=1e-4)
    # Root angular velocity: log(q(i+1) q(i-1)*) / 2dt, ends repeated (their _so3_derivative).
    def qmul(a, b):
        w1, x1, y1, z1 = a.T; w2, x2, y2, z2 = b.T
        return np.stack([w1*w2 - x1*x2 - y1*y2 - z1*z2, w1*x2 + x1*w2 + y1*z2 - z1*y2,
                         w1*y2 - x1*z2 + y1*w2 + z1*x2, w1*z2 + x1*y2 - y1*x2 + z1*w2], 1)
    def log(q):
        q = np.where(q[:, :1] < 0, -q, q); s = np.linalg.norm(q[:, 1:], axis=1)
        ang = 2 * np.arctan2(s, q[:, 0])
        return q[:, 1:] * np.where(s > 1e-12, ang / np.where(s > 1e-12, s, 1), 2.0)[:, None]
    conj = quat * np.array([1, -1, -1, -1])
    w = log(qmul(quat[2:], conj[:-2])) / (2 * dt)
    w = np.concatenate([w[:1], w, w[-1:]])
    assert np.allclose(t["body_ang_vel_w"][:, 0], w, atol=1e-4)

    # Every body: FK of the resampled state (numpy, from the URDF) ...
    X = fk(pos, quat_wxyz_to_R(quat), {n: jp[:, sdk.index(n)] for n in names})
    for i, b in enumerate(bodies):
        assert np.abs(t["body_pos_w"][:, i] - X[b][0]).max() < 2e-5, b
        R = X[b][1]
        Rq = quat_wxyz_to_R(t["body_quat_w"][:, i].astype(float))
        assert np.abs(Rq - R).max() < 1e-5, b
    # ... and its velocity J·q̇ agrees with central differences of its positions.
    P = t["body_pos_w"].astype(float)
    fd = (P[2:] - P[:-2]) / (2 * dt)
    worst_fd = max(worst_fd, np.abs(fd - t["body_lin_vel_w"][1:-1]).max())
    fastest = max(fastest, np.abs(fd).max())
    Qn = t["body_quat_w"][2:].astype(float).reshape(-1, 4)
    Qp = t["body_quat_w"][:-2].astype(float).reshape(-1, 4) * np.array([1, -1, -1, -1])
    wfd = (log(qmul(Qn, Qp)) / (2 * dt)).reshape(N - 2, B, 3)
    worst_fd_w = max(worst_fd_w, np.abs(wfd - t["body_ang_vel_w"][1:-1]).max())

print("worst |J qdot - finite difference| = %.2e m/s, %.2e rad/s (fastest body %.2f m/s)"
      % (worst_fd, worst_fd_w, fastest))
assert fastest > 0.2, fastest
assert worst_fd < 5e-3 and worst_fd_w < 1e-2, (worst_fd, worst_fd_w)
print("EXPORTS OK", len(samples))
)PY";

std::string MjcfArg() {
  if (SharedDir().empty()) return "";
  const fs::path mjcf = SharedDir() / "robots/unitree_g1/g1_29dof.xml";
  return fs::exists(mjcf) ? " " + mjcf.string() : "";
}

const char* kAllExports = " --set output.exports=[gmr_pkl,csv,tracking_npz]";

TEST(Exports, PythonReadsEveryExportOfARun) {
  ScratchDir dir("exports-run");
  const fs::path corpus = DemoCorpus(6, 6, 5);
  const fs::path job = WriteTestJob(dir.path(), corpus, DefaultTestStages());
  CommandResult r =
      RunIkeer("run " + job.string() + " --out " + (dir / "out").string() + kAllExports);
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  CommandResult py =
      RunPython(kExportsReader, (dir / "out").string() + " " + G1().urdf_path.string() + MjcfArg());
  EXPECT_EQ(py.exit_code, 0) << py.output;
  EXPECT_THAT(py.output, ::testing::HasSubstr("EXPORTS OK"));
  std::cout << py.output;
}

// Every file under OUT/exports (relative path -> bytes).
std::map<std::string, std::string> ExportFiles(const fs::path& out) {
  std::map<std::string, std::string> files;
  if (!fs::exists(out / "exports")) return files;
  for (const auto& e : fs::recursive_directory_iterator(out / "exports")) {
    if (e.is_regular_file()) {
      files[fs::relative(e.path(), out).string()] = ReadTextFile(e.path());
    }
  }
  return files;
}

// Killed at a commit step and resumed with another thread count, the exports are the same
// files, byte for byte, as an uninterrupted single-threaded run's, each exactly once.
TEST(Exports, ResumeAndThreadCountGiveIdenticalFiles) {
  ScratchDir dir("exports-resume");
  const fs::path corpus = DemoCorpus(6, 6, 5);
  const fs::path job = WriteTestJob(dir.path(), corpus, DefaultTestStages());
  const std::string a = (dir / "a").string(), b = (dir / "b").string();
  CommandResult ref =
      RunIkeer("run " + job.string() + " --out " + a + " --threads 1" + kAllExports);
  ASSERT_TRUE(ref.exit_code == 0 || ref.exit_code == 3) << ref.output;
  CommandResult killed =
      RunIkeer("run " + job.string() + " --out " + b + " --threads 2" + kAllExports,
               "IKEER_FAULT=kept_committed:2");
  EXPECT_NE(killed.exit_code, 0);
  // What a kill in the middle of writing an export leaves, for a sequence not done yet: the
  // resumed run removes it. A temporary of a sequence this task does not own (another task of a
  // sharded run may be writing it) stays.
  std::string pending_id;
  for (const std::string& line : ReadLines(fs::path(a) / "manifest.jsonl")) {
    const std::string id = nlohmann::json::parse(line).at("id").get<std::string>();
    if (!fs::exists(fs::path(b) / "exports/csv" / (id + ".csv"))) pending_id = id;
  }
  ASSERT_FALSE(pending_id.empty()) << "the kill left no sequence to redo";
  const fs::path half = fs::path(b) / "exports/csv" / ("." + pending_id + ".csv.tmp-4242");
  const fs::path foreign = fs::path(b) / "exports/csv/.other_task_seq.csv.tmp-77";
  WriteTextFile(half, "0.1,0.2");
  WriteTextFile(foreign, "0.1,0.2");
  CommandResult resumed =
      RunIkeer("run " + job.string() + " --out " + b + " --threads 2" + kAllExports);
  ASSERT_TRUE(resumed.exit_code == 0 || resumed.exit_code == 3) << resumed.output;
  EXPECT_FALSE(fs::exists(half));
  EXPECT_TRUE(fs::exists(foreign));
  fs::remove(foreign);
  const auto fa = ExportFiles(a), fb = ExportFiles(b);
  EXPECT_GE(fa.size(), 3u * 4);
  ASSERT_EQ(fa.size(), fb.size());
  for (const auto& [name, bytes] : fa) {
    auto it = fb.find(name);
    ASSERT_NE(it, fb.end()) << name;
    EXPECT_TRUE(it->second == bytes) << name << " differs";
  }
  EXPECT_EQ(ReadTextFile(fs::path(a) / "manifest.jsonl"),
            ReadTextFile(fs::path(b) / "manifest.jsonl"));
}

// `exports` changes the config hash only when used, and `exports: [gmr_npz]` is the same job as
// the older `gmr_export: true`; the list is canonical (order and repeats do not matter).
TEST(Exports, ConfigHashOnlyChangesWhenAsked) {
  ScratchDir dir("exports-hash");
  fs::create_directories(dir / "corpus");
  WriteTextFile(dir / "job.yaml", "name: t\ncorpus:\n  path: corpus\nstages:\n  - stage: noop\n");
  struct Noop : curation::Stage {
    curation::StageResult Process(curation::Sequence&) override {
      return curation::StageResult::Keep();
    }
  };
  curation::StageRegistry registry;
  registry.Register({"noop", "test", curation::ParamDecls(),
                     [](const curation::Params&, const curation::JobResources&) {
                       return std::make_unique<Noop>();
                     }});
  auto load = [&](std::vector<std::string> sets) {
    return curation::LoadJobConfig((dir / "job.yaml").string(), sets, registry);
  };
  const curation::JobConfig plain = load({});
  EXPECT_FALSE(plain.SemanticJson()["output"].contains("exports"));
  EXPECT_FALSE(plain.SemanticJson()["output"].contains("tracking_fps"));
  EXPECT_EQ(load({"output.exports=[]"}).Hash(), plain.Hash());
  EXPECT_EQ(load({"output.exports=[gmr_npz]"}).Hash(), load({"output.gmr_export=true"}).Hash());
  EXPECT_EQ(load({"output.exports=[tracking_npz,csv,csv]"}).output.exports,
            (std::vector<std::string>{"csv", "tracking_npz"}));
  EXPECT_EQ(load({"output.exports=[tracking_npz,csv]"}).Hash(),
            load({"output.exports=[csv,tracking_npz]"}).Hash());
  EXPECT_NE(load({"output.exports=[csv]"}).Hash(), plain.Hash());
  // tracking_fps matters only to the tracking export.
  EXPECT_EQ(load({"output.exports=[csv]", "output.tracking_fps=30"}).Hash(),
            load({"output.exports=[csv]"}).Hash());
  EXPECT_NE(load({"output.exports=[tracking_npz]", "output.tracking_fps=30"}).Hash(),
            load({"output.exports=[tracking_npz]"}).Hash());
}

TEST(Exports, UnknownFormatIsAConfigError) {
  ScratchDir dir("exports-config");
  const fs::path corpus = DemoCorpus(6, 6, 5);
  const fs::path job = WriteTestJob(dir.path(), corpus, DefaultTestStages());
  CommandResult r = RunIkeer("run " + job.string() + " --out " + (dir / "out").string() +
                             " --set output.exports=[csv,bvh]");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_THAT(r.output, ::testing::HasSubstr("output.exports[1]"));
  EXPECT_THAT(r.output, ::testing::HasSubstr("unknown export 'bvh'"));
  EXPECT_FALSE(fs::exists(dir / "out" / "exports"));
  CommandResult fps = RunIkeer("run " + job.string() + " --out " + (dir / "out2").string() +
                               " --set output.tracking_fps=0");
  EXPECT_EQ(fps.exit_code, 2) << fps.output;
  EXPECT_THAT(fps.output, ::testing::HasSubstr("output.tracking_fps"));
}

}  // namespace
}  // namespace ikeer::testing
