"""The Python tests' fixture (a ctest FIXTURES_SETUP step): a short demo corpus made by
`ikeer make-demo-corpus`, curated by the shipped main job `configs/demo.yaml` (the full method,
both filters, trimming) into FIXTURE/run with small shards, so that the tests see real shards
with several shards per split and trimmed sequences.

    make_fixture.py IKEER_BINARY SOURCE_DIR FIXTURE_DIR
"""

import json
import os
import shutil
import subprocess
import sys

# 9 sequences x 12 s, seed 11, two thirds with one defect: the run keeps clean sequences whole,
# trims local defects (floating, glitches) into >= 4 s pieces and drops the rest. Checked below
# so a change of the generator that loses these cases fails here, not silently in the tests.
SEQUENCES, SECONDS, SEED, DEFECT_FRACTION = 9, 12, 11, 0.67


def run(cmd):
    print("+", " ".join(cmd), flush=True)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    print(r.stdout[-4000:])
    return r.returncode


def main():
    ikeer, source, fixture = sys.argv[1:4]
    shutil.rmtree(fixture, ignore_errors=True)
    os.makedirs(fixture)
    corpus, out = os.path.join(fixture, "corpus"), os.path.join(fixture, "run")
    if run([ikeer, "make-demo-corpus", "--out", corpus, "--sequences", str(SEQUENCES),
            "--seconds", str(SECONDS), "--seed", str(SEED),
            "--defect-fraction", str(DEFECT_FRACTION)]) != 0:
        sys.exit("make-demo-corpus failed")
    rc = run([ikeer, "run", os.path.join(source, "configs", "demo.yaml"), "--out", out,
              "--threads", "2", "--set", f"corpus.path={corpus}",
              "--set", "output.shard_max_samples=2", "--set", "run.progress=none"])
    if rc not in (0, 3):  # 3: some sequences failed (a corrupt file of the corpus), by design
        sys.exit(f"ikeer run exited {rc}")
    with open(os.path.join(out, "manifest.jsonl")) as f:
        manifest = [json.loads(line) for line in f]
    pieces = [r for r in manifest if "trim" in r]
    whole = [r for r in manifest if "trim" not in r]
    with open(os.path.join(out, "train.index.json")) as f:
        train = json.load(f)
    print(f"fixture: {len(manifest)} manifest rows ({len(whole)} whole, {len(pieces)} trimmed "
          f"pieces), {len(train['shardlist'])} train shards")
    if not pieces or not whole or len(train["shardlist"]) < 3:
        sys.exit("fixture: expected whole sequences, trimmed pieces and >= 3 train shards")


if __name__ == "__main__":
    main()
