#!/usr/bin/env python3
"""Browser tests of `ikeer view` and `ikeer render` (registered in tests/CMakeLists.txt).

  viewer_browser_test.py setup   --work DIR ...   a demo corpus + run, the viewer pages
  viewer_browser_test.py browser --work DIR ...   the page in headless Chromium
  viewer_browser_test.py load100 --work DIR ...   a 100-sample run's page: load time (printed)
  viewer_browser_test.py render  --work DIR ...   ikeer render's mp4 (ffprobe)

The oracles are outside the page's code: where the robot's pelvis and hands are comes from this
file's own forward kinematics of the project's URDF on the shard's root pose and joint angles
(not from ikeer's FK, which the page embeds), projected with the page's camera matrices and
compared with where colour-coded marker spheres are found in the screenshot's pixels.
"""
import argparse
import io
import json
import math
import os
import subprocess
import sys
import tarfile
import time
import xml.etree.ElementTree as ET

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

FAILS = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        FAILS.append(what)


def run(cmd, **kw):
    print("$ " + " ".join(cmd), flush=True)
    t = time.time()
    r = subprocess.run(cmd, check=False, capture_output=True, text=True, **kw)
    if r.returncode not in (0, 3):
        sys.stderr.write(r.stdout + r.stderr)
        raise SystemExit("command failed (exit %d): %s" % (r.returncode, " ".join(cmd)))
    print("  (%.1f s) %s" % (time.time() - t, r.stderr.strip().splitlines()[-1] if r.stderr.strip() else ""),
          flush=True)
    return r.stdout


def make_run(a, name, sequences, seconds, defects):
    corpus = os.path.join(a.work, name + "_corpus")
    out = os.path.join(a.work, name)
    if not os.path.exists(os.path.join(corpus, "train_test_split.csv")):
        run([a.ikeer, "make-demo-corpus", "--out", corpus, "--sequences", str(sequences),
             "--seconds", str(seconds), "--seed", "7", "--defect-fraction", str(defects)])
    run([a.ikeer, "run", os.path.join(a.source, "configs", "demo.yaml"), "--out", out,
         "--set", "corpus.path=" + corpus, "--threads", "2", "--restart"])
    return out


# ---- independent forward kinematics of the URDF ---------------------------------------------

def rpy(r, p, y):
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def axis_angle(axis, q):
    k = np.asarray(axis, float) / np.linalg.norm(axis)
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + math.sin(q) * K + (1 - math.cos(q)) * K @ K


class Urdf:
    def __init__(self, path):
        root = ET.parse(path).getroot()
        self.joints = {}  # child link -> (parent, name, type, xyz, R_origin, axis)
        for j in root.findall("joint"):
            o = j.find("origin")
            xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
            r = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
            ax = j.find("axis")
            axis = [float(v) for v in ax.get("xyz").split()] if ax is not None else [1, 0, 0]
            self.joints[j.find("child").get("link")] = (
                j.find("parent").get("link"), j.get("name"), j.get("type"), np.array(xyz), rpy(*r), axis)

    def link_position(self, link, p_WR, R_WR, q_by_name, p_FM=(0, 0, 0)):
        """World position of point p_FM of `link` (its origin by default)."""
        chain = []
        while link in self.joints:
            chain.append(self.joints[link])
            link = self.joints[link][0]
        R, p = R_WR, np.asarray(p_WR, float)
        for parent, name, kind, xyz, R_o, axis in reversed(chain):
            p = p + R @ xyz
            R = R @ R_o
            if kind in ("revolute", "continuous"):
                R = R @ axis_angle(axis, q_by_name[name])
        return p + R @ np.asarray(p_FM, float)


def quat_xyzw_to_matrix(x, y, z, w):
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def read_sample(run_dir, key):
    for row in open(os.path.join(run_dir, "manifest.jsonl")):
        row = json.loads(row)
        for s in row.get("samples", [row]):
            if s.get("key", row["id"]) == key:
                shard = os.path.join(run_dir, "shards", s["shard"])
                out = {}
                with tarfile.open(shard) as tar:
                    for m in tar.getmembers():
                        k, ext = m.name.split(".", 1)
                        if k != key:
                            continue
                        data = tar.extractfile(m).read()
                        out[ext] = np.load(io.BytesIO(data)) if ext.endswith(".npy") else data
                out["meta"] = json.loads(out["json"])
                return out
    raise KeyError(key)


# ---- pixels ---------------------------------------------------------------------------------

def load_png(png):
    from PIL import Image
    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).astype(int)


def blob_centre(img, colour, rect):
    """Centroid of the pixels of one pure marker colour (r, g, b in {0, 255}) inside the 3-D
    view's rectangle (the timeline below it has red marks of its own)."""
    x0, y0 = int(round(rect["x"])), int(round(rect["y"]))
    view = img[y0:y0 + int(rect["height"]), x0:x0 + int(rect["width"])]
    want = np.array(colour)
    mask = np.all(np.where(want > 0, view >= 200, view <= 70), axis=2)
    ys, xs = np.nonzero(mask)
    if len(xs) < 10:
        return None, len(xs)
    return (x0 + xs.mean() + 0.5, y0 + ys.mean() + 0.5), len(xs)


def project(cam, p_W):
    V = np.array(cam["view"]).reshape(4, 4).T  # three.js stores column-major
    P = np.array(cam["projection"]).reshape(4, 4).T
    c = P @ V @ np.append(p_W, 1.0)
    ndc = c[:3] / c[3]
    r = cam["canvas"]
    return (r["x"] + (ndc[0] + 1) / 2 * r["width"], r["y"] + (1 - ndc[1]) / 2 * r["height"])


def open_page(b, page, hash_=""):
    t = time.time()
    b.call("Page.navigate", {"url": "file://" + os.path.abspath(page) + hash_})
    b.wait_for("window.ikeerView && ikeerView.ready", timeout=120)
    return time.time() - t


# ---- the tests ------------------------------------------------------------------------------

def cmd_setup(a):
    os.makedirs(a.work, exist_ok=True)
    out = make_run(a, "run", 4, 8, 0.5)
    run([a.ikeer, "view", out, "--out", os.path.join(a.work, "view.html")])
    meshes = os.path.join(a.shared, "robots", "unitree_g1", "meshes")
    if os.path.isdir(meshes):
        run([a.ikeer, "view", out, "--meshes", meshes, "--out", os.path.join(a.work, "view_meshes.html")])
    # Bad input: a folder that is not a run, an unknown sample.
    r = subprocess.run([a.ikeer, "view", a.work, "--out", os.path.join(a.work, "x.html")],
                       capture_output=True, text=True)
    check(r.returncode == 2 and "run.json" in r.stderr, "a folder without run.json: exit 2 naming run.json")
    r = subprocess.run([a.ikeer, "view", out, "--sample", "no_such_key", "--out", os.path.join(a.work, "x.html")],
                       capture_output=True, text=True)
    check(r.returncode == 2 and "no_such_key" in r.stderr, "an unknown --sample: exit 2 naming the key")


def first_sample(run_dir):
    row = json.loads(open(os.path.join(run_dir, "manifest.jsonl")).readline())
    return row.get("samples", [row])[0].get("key", row["id"])


def cmd_browser(a):
    run_dir = os.path.join(a.work, "run")
    page = os.path.join(a.work, "view.html")
    b = cdp.Browser(width=1280, height=800)
    try:
        seconds = open_page(b, page)
        print("page opened in %.2f s" % seconds)
        key = b.evaluate("ikeerView.key")
        sample = read_sample(run_dir, key)
        T = sample["dof.npy"].shape[0]
        fps = sample["meta"]["fps"]
        check(b.evaluate("ikeerView.sampleInfo().frames") == T, "the page shows the sample's %d frames" % T)

        # Where FK puts the pelvis and hands, against where the markers are drawn.
        urdf = Urdf(os.path.join(a.source, "configs", "robots", "unitree_g1_29dof", "g1_29dof.urdf"))
        names = sample["meta"]["joint_names"]
        # The markers are where the job's keypoint map tracks the human pelvis and wrists (a link
        # and a point in it; the G1's wrist keypoints are its wrist_yaw links' origins).
        where = b.evaluate("ikeerView.markerLinks()")
        check(where["left_hand"]["link"] == "left_wrist_yaw_link", "left hand marker on the G1's wrist keypoint link")
        colours = {"pelvis": (255, 0, 0), "left_hand": (0, 255, 0), "right_hand": (0, 0, 255)}
        links = {m: (colours[m], where[m]["link"], where[m]["p"]) for m in colours}
        for t in (T // 3, (2 * T) // 3):
            p_WR = sample["root_pos.npy"][t].astype(float)
            R_WR = quat_xyzw_to_matrix(*sample["root_quat.npy"][t].astype(float))
            q = dict(zip(names, sample["dof.npy"][t].astype(float)))
            b.evaluate("ikeerView.setHuman('off'); ikeerView.setFrame(%d)" % t)
            for marker, (colour, link, p_FM) in links.items():
                b.evaluate("ikeerView.setMarkers(true, '%s')" % marker)
                cam = b.evaluate("ikeerView.camera()")
                img = load_png(b.screenshot(os.path.join(a.work, "marker_%s_%d.png" % (marker, t))))
                found, n = blob_centre(img, colour, cam["canvas"])
                expected = project(cam, urdf.link_position(link, p_WR, R_WR, q, p_FM))
                if found is None:
                    check(False, "frame %d: %s marker visible (%d px)" % (t, marker, n))
                    continue
                err = math.hypot(found[0] - expected[0], found[1] - expected[1])
                print("  frame %d %-10s FK (%.1f, %.1f) px, drawn (%.1f, %.1f) px, %d px, error %.2f px" %
                      (t, marker, expected[0], expected[1], found[0], found[1], n, err))
                check(err < 3.0, "frame %d: %s drawn within 3 px of the URDF FK projection (%.2f px)" % (t, marker, err))
        b.evaluate("ikeerView.setMarkers(false); ikeerView.setHuman('beside')")

        # Scrubbing changes the picture (the 3-D view; the timeline's playhead moves too).
        cam = b.evaluate("ikeerView.camera()")["canvas"]
        crop = lambda img: img[int(cam["y"]):int(cam["y"] + cam["height"]), int(cam["x"]):int(cam["x"] + cam["width"])]
        b.evaluate("ikeerView.setFrame(0)")
        first = crop(load_png(b.screenshot(os.path.join(a.work, "frame_first.png"))))
        b.evaluate("ikeerView.setFrame(%d)" % (T - 1))
        last = crop(load_png(b.screenshot(os.path.join(a.work, "frame_last.png"))))
        changed = np.mean(np.any(np.abs(first - last) > 30, axis=2))
        print("  scrub 0 -> %d: %.2f %% of the 3-D view's pixels changed" % (T - 1, 100 * changed))
        check(changed > 0.002, "scrubbing to another frame changes the 3-D view")
        b.evaluate("ikeerView.setFrame(0)")
        again = crop(load_png(b.screenshot()))
        check(np.mean(np.any(np.abs(first - again) > 30, axis=2)) < 0.001,
              "scrubbing back to frame 0 gives the same picture")

        # The speech: the audio element holds the sample's audio, as long as the sample.
        duration = b.evaluate("ikeerView.audioDuration()")
        wav_seconds = (len(sample["audio.wav"]) - 44) / 4.0 / 16000  # float32 WAV: samples / rate
        print("  audio element %.4f s, sample %d frames / %g fps = %.4f s, shard wav ~%.4f s" %
              (duration, T, fps, T / fps, wav_seconds))
        check(abs(duration - T / fps) < 0.002, "the audio element's duration equals the sample's")

        # Playback: frames shown per second while playing (printed, not asserted).
        b.evaluate("ikeerView.play()")
        time.sleep(2.0)
        stats = b.evaluate("ikeerView.playStats()")
        b.evaluate("ikeerView.pause()")
        print("  playing %.2f s: %.1f display frames/s, %.1f motion frames/s shown (sample %g fps)" %
              (stats["seconds"], stats["rafTicks"] / max(1e-9, stats["seconds"]),
               stats["framesShown"] / max(1e-9, stats["seconds"]), fps))
        check(stats["framesShown"] > 0, "playing advances the motion")

        # Every sample of the run can be selected.
        keys = b.evaluate("Array.from(JSON.parse(document.getElementById('ikeer-run').textContent).samples, s => s.key)")
        for k in keys:
            check(b.evaluate("ikeerView.selectSample(%s) && ikeerView.key === %s" % (json.dumps(k), json.dumps(k))),
                  "sample %s selectable" % k)
        errors = b.console_errors() + b.evaluate("ikeerView.errors")
        check(not errors, "no console errors (%s)" % errors)
        b.screenshot(os.path.join(a.work, "view.png"))

        meshes = os.path.join(a.work, "view_meshes.html")
        if os.path.exists(meshes):
            b.events.clear()
            seconds = open_page(b, meshes, "#frame=%d" % (T // 2))
            print("mesh page opened in %.2f s" % seconds)
            b.screenshot(os.path.join(a.work, "view_meshes.png"))
            errors = b.console_errors() + b.evaluate("ikeerView.errors")
            check(not errors, "mesh page: no console errors (%s)" % errors)
    finally:
        b.close()


def cmd_load100(a):
    out = make_run(a, "run100", 100, 6, 0.0)
    page = os.path.join(a.work, "view100.html")
    run([a.ikeer, "view", out, "--out", page])
    n = sum(1 for _ in open(os.path.join(out, "manifest.jsonl")))
    print("  %d sample(s), page %.1f MiB" % (n, os.path.getsize(page) / 2 ** 20))
    check(n >= 100, "the run has at least 100 samples")
    b = cdp.Browser(width=1280, height=800)
    try:
        seconds = open_page(b, page)
        parsed = b.evaluate("performance.getEntriesByType('navigation')[0].domContentLoadedEventEnd") / 1000
        print("  %d-sample page: navigate -> ready in %.2f s (HTML parsed and scripts run after %.2f s)" %
              (n, seconds, parsed))
        rows = b.evaluate("document.querySelectorAll('#samples tbody tr').length")
        check(rows == n, "the picker lists every sample (%d)" % rows)
        errors = b.console_errors() + b.evaluate("ikeerView.errors")
        check(not errors, "no console errors (%s)" % errors)
    finally:
        b.close()

    # A 60 s sample: does it play at the display rate? (printed, not asserted)
    out60 = make_run(a, "run60", 1, 60, 0.0)
    page60 = os.path.join(a.work, "view60.html")
    run([a.ikeer, "view", out60, "--out", page60])
    b = cdp.Browser(width=1280, height=800)
    try:
        seconds = open_page(b, page60)
        info = b.evaluate("ikeerView.sampleInfo()")
        b.evaluate("ikeerView.play()")
        time.sleep(4.0)
        stats = b.evaluate("ikeerView.playStats()")
        b.evaluate("ikeerView.pause()")
        print("  %.1f s sample (page ready in %.2f s): over %.2f s of playing, %.1f display frames/s, "
              "%.1f motion frames/s shown of %g" %
              (info["frames"] / info["fps"], seconds, stats["seconds"],
               stats["rafTicks"] / max(1e-9, stats["seconds"]),
               stats["framesShown"] / max(1e-9, stats["seconds"]), info["fps"]))
        check(stats["framesShown"] > 0, "the 60 s sample plays")
        errors = b.console_errors() + b.evaluate("ikeerView.errors")
        check(not errors, "60 s page: no console errors (%s)" % errors)
    finally:
        b.close()


def ffprobe(path, *args):
    return json.loads(subprocess.run(["ffprobe", "-v", "error", "-of", "json"] + list(args) + [path],
                                     check=True, capture_output=True, text=True).stdout)


def cmd_render(a):
    run_dir = os.path.join(a.work, "run")
    key = first_sample(run_dir)
    sample = read_sample(run_dir, key)
    T = sample["dof.npy"].shape[0]
    fps = sample["meta"]["fps"]
    mp4 = os.path.join(a.work, key + ".mp4")
    run([a.ikeer, "render", run_dir, "--sample", key, "--out", mp4, "--width", "640", "--height", "400"])
    info = ffprobe(mp4, "-count_frames", "-show_streams", "-show_format")
    video = [s for s in info["streams"] if s["codec_type"] == "video"]
    audio = [s for s in info["streams"] if s["codec_type"] == "audio"]
    check(len(video) == 1 and len(audio) == 1, "one video and one audio stream")
    frames = int(video[0]["nb_read_frames"])
    rate = video[0]["r_frame_rate"].split("/")
    rate = float(rate[0]) / float(rate[1])
    vdur = frames / rate
    print("  video: %d frames at %g fps = %.3f s; sample %d frames at %g fps = %.3f s; audio %s s" %
          (frames, rate, vdur, T, fps, T / fps, audio[0].get("duration")))
    check(frames == T, "the video has the sample's %d frames (%d)" % (T, frames))
    check(abs(rate - fps) < 1e-6, "the video runs at the sample's frame rate")
    check(abs(float(audio[0]["duration"]) - T / fps) < 0.05, "the audio lasts as long as the sample")
    # The audio stream is the sample's speech: decode it and correlate with the shard's wav.
    pcm = subprocess.run(["ffmpeg", "-v", "error", "-i", mp4, "-f", "f32le", "-ac", "1", "-ar", "16000", "-"],
                         check=True, capture_output=True).stdout
    got = np.frombuffer(pcm, dtype="<f4").astype(float)
    data = sample["audio.wav"]
    pos = data.find(b"data")
    want = np.frombuffer(data[pos + 8:], dtype="<f4").astype(float)
    n = min(len(got), len(want)) - 4000
    best = max(np.corrcoef(got[lag:lag + n], want[:n])[0, 1] for lag in range(0, 3000, 1))
    print("  audio: %d decoded samples vs %d in the shard, best correlation %.4f" % (len(got), len(want), best))
    check(best > 0.95, "the mp4's audio is the sample's speech (correlation %.3f)" % best)


def main():
    p = argparse.ArgumentParser()
    p.add_argument("step", choices=["setup", "browser", "load100", "render"])
    p.add_argument("--ikeer", required=True)
    p.add_argument("--source", required=True)
    p.add_argument("--shared", required=True)
    p.add_argument("--work", required=True)
    a = p.parse_args()
    {"setup": cmd_setup, "browser": cmd_browser, "load100": cmd_load100, "render": cmd_render}[a.step](a)
    if FAILS:
        print("%d check(s) failed" % len(FAILS))
        return 1
    print("all checks passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
