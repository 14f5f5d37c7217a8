"""The end-to-end demo job (ctest `demo_job`): what `tools/demo` does, on a corpus small enough
for the sanitizer pass — `ikeer make-demo-corpus`, the shipped main job `configs/demo.yaml`
(the full method, both filters, trimming) with two threads, then `ikeer workspace`, `ikeer view`
and `ikeer report`. It is the one pipeline run `tools/test --sanitize` keeps (the other
fixture-driven runs carry the `sanitize_skip` label; tests/CMakeLists.txt), so every stage,
the engine, the shard writer and the report code run under ASan + UBSan on every CI run.

    demo_job_test.py IKEER_BINARY SOURCE_DIR WORK_DIR

The truth is the generator's defects.json: 10 sequences of 8 s (seed 7, defect fraction 0.75)
hold two clean sequences and one of each of the eight defect kinds, including the file-level
ones (a truncated .npz, a missing WAV, audio shorter than the motion), so the error paths of the
readers run too. Checked: the exit code (3: a sequence failed, the truncated file), no sanitizer
report, every sequence with exactly one outcome, the truncated file failing in `load` with its
path named, the clean sequences kept, the shard indexes holding every manifest row, and the
workspace, viewer and report files readable by octomap's format header and Python's XML parser.
"""

import json
import os
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

SEQUENCES, SECONDS, SEED, DEFECT_FRACTION = 10, 8, 7, 0.75
SANITIZER_MARKS = ("AddressSanitizer", "LeakSanitizer", "UndefinedBehaviorSanitizer",
                   "runtime error:")
failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAIL:", what, flush=True)


def run(cmd, ok_codes=(0,)):
    print("+", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(r.stdout[-3000:], flush=True)
    marks = [m for m in SANITIZER_MARKS if m in r.stdout]
    check(not marks, f"{os.path.basename(cmd[1])}: sanitizer report ({', '.join(marks)})")
    check(r.returncode in ok_codes, f"{cmd[1]}: exit {r.returncode}, expected {ok_codes}")
    return r


def jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def main():
    ikeer, source, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    corpus, out = os.path.join(work, "corpus"), os.path.join(work, "run")
    job = os.path.join(source, "configs", "demo.yaml")
    corpus_set = "corpus.path=" + corpus

    run([ikeer, "make-demo-corpus", "--out", corpus, "--sequences", str(SEQUENCES), "--seconds",
         str(SECONDS), "--seed", str(SEED), "--defect-fraction", str(DEFECT_FRACTION)])
    with open(os.path.join(corpus, "defects.json")) as f:
        truth = {s["id"]: s.get("defect", "clean") for s in json.load(f)["sequences"]}
    kinds = sorted(set(truth.values()))
    print("corpus:", len(truth), "sequences,", kinds, flush=True)
    check(len(truth) == SEQUENCES and "clean" in kinds and "truncated_npz" in kinds and
          "missing_audio" in kinds, "the corpus has clean sequences and the file-level defects")

    # 3: some sequences failed (the truncated .npz), by design, as in tools/demo.
    run([ikeer, "run", job, "--out", out, "--threads", "2", "--set", corpus_set,
         "--set", "run.progress=none"], ok_codes=(3,))
    manifest = jsonl(os.path.join(out, "manifest.jsonl"))
    rejected = jsonl(os.path.join(out, "rejected.jsonl"))
    kept = {}
    for row in manifest:
        kept.setdefault(row["id"], []).append(row)
    outcome = {r["id"]: r for r in rejected}
    for seq, defect in sorted(truth.items()):
        n = (seq in kept) + (seq in outcome)
        check(n == 1, f"{seq} ({defect}): {n} outcomes (kept and/or rejected), expected 1")
        if defect == "clean":
            check(seq in kept, f"{seq} (clean) was not kept")
        if defect == "truncated_npz":
            r = outcome.get(seq, {})
            check(r.get("decision") == "fail" and r.get("stage") == "load" and
                  f"{seq}.npz" in r.get("details", ""),
                  f"{seq} (truncated_npz): expected a load failure naming the file, got {r}")
    shard_samples = 0
    for split in ("train", "val", "test"):
        index = os.path.join(out, f"{split}.index.json")
        if os.path.exists(index):
            with open(index) as f:
                shard_samples += sum(s["nsamples"] for s in json.load(f)["shardlist"])
    check(manifest and shard_samples == len(manifest),
          f"shard indexes hold {shard_samples} samples, the manifest {len(manifest)} rows")

    run([ikeer, "workspace", job, "--out", out, "--set", corpus_set])
    ws = os.path.join(out, "workspace")
    maps = [f for f in os.listdir(ws) if f.endswith(".bt")] if os.path.isdir(ws) else []
    check(len(maps) == 2, f"workspace: {len(maps)} reachability maps, expected one per wrist")
    for m in maps:
        with open(os.path.join(ws, m), "rb") as f:
            check(f.read(28) == b"# Octomap OcTree binary file", f"{m}: not an OctoMap .bt file")
    try:
        check(ET.parse(os.path.join(ws, "workspace.svg")).getroot().tag.endswith("svg"),
              "workspace.svg is not an SVG")
    except (OSError, ET.ParseError) as e:
        check(False, f"workspace.svg: {e}")

    view = os.path.join(out, "view.html")
    run([ikeer, "view", out, "--out", view])
    run([ikeer, "report", out])
    for page in (view, os.path.join(out, "report.html")):
        check(os.path.exists(page) and os.path.getsize(page) > 1000, f"{page}: missing or empty")

    if failures:
        sys.exit(f"demo job: {len(failures)} check(s) failed")
    print(f"demo job: {len(manifest)} samples kept from {len(kept)} sequences, "
          f"{len(rejected)} rejected; workspace, viewer and report written")


if __name__ == "__main__":
    main()
