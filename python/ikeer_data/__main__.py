"""`python3 -m ikeer_data stats OUT [--split train] [--fields motion,mel]`: the corpus statistics
(cached in OUT/cache/ikeer_data/) as JSON; `... windows OUT --window-s 2`: windows per split."""

import argparse
import json
import sys

from .dataset import ShardDataset
from .index import available_splits
from .stats import corpus_stats


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python3 -m ikeer_data")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("stats", help="per-channel mean/std of per-frame fields (cached)")
    s.add_argument("run", help="a run's output folder (or an index file)")
    s.add_argument("--split", default="train")
    s.add_argument("--fields", default="motion", help="comma-separated, e.g. motion,mel")
    s.add_argument("--no-cache", action="store_true", help="recompute, write no cache")
    w = sub.add_parser("windows", help="samples and windows per split")
    w.add_argument("run")
    w.add_argument("--window-s", type=float, default=2.0)
    w.add_argument("--hop-s", type=float, default=None)
    a = p.parse_args(argv)
    try:
        if a.command == "stats":
            stats = corpus_stats(a.run, a.split, a.fields.split(","), cache=not a.no_cache)
            json.dump({k: {"frames": v["frames"], "mean": v["mean"].tolist(),
                           "std": v["std"].tolist()} for k, v in stats.items()},
                      sys.stdout, indent=1)
            print()
        else:
            for split in available_splits(a.run):
                ds = ShardDataset(a.run, split, a.window_s, a.hop_s, fields=("motion",))
                print(f"{split}: {len(ds.index.shards)} shards, {ds.index.nsamples} samples, "
                      f"{ds.num_windows()} windows")
    except (OSError, ValueError) as e:
        print(f"ikeer_data: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
