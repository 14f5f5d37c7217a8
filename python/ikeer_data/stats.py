"""Corpus statistics for normalisation: per-channel mean and std of per-frame fields.

Computed over every frame of every sample of a split (not over windows, so they do not depend on
window_s / hop_s), in float64, by merging per-sample moments (Chan et al.), shards in index
order: the result is the same on every machine. std is the population std (divide by N).

Cached as JSON, once per split (every field asked for), in `OUT/cache/ikeer_data/stats-{split}.json`
(or under $XDG_CACHE_HOME/ikeer_data/ when the run folder is read-only). The cache records a
fingerprint of the index and of every shard's size and modification time, and is recomputed
when they change.
"""

import hashlib
import json
import os
from typing import Dict, Optional, Sequence

import numpy as np

from .index import load_index
from .shard_reader import iter_samples
from .windows import FRAME_FIELDS

STATS_VERSION = 1


def _fingerprint(index) -> str:
    h = hashlib.sha256()
    h.update(f"ikeer_data-stats-v{STATS_VERSION}\n".encode())
    with open(index.path, "rb") as f:
        h.update(f.read())
    for s in index.shards:
        st = os.stat(s.path)
        h.update(f"{s.url}\t{st.st_size}\t{st.st_mtime_ns}\n".encode())
    return h.hexdigest()


def _cache_paths(index):
    yield os.path.join(index.root, "cache", "ikeer_data", f"stats-{index.split}.json")
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    tag = hashlib.sha256(index.path.encode()).hexdigest()[:16]
    yield os.path.join(base, "ikeer_data", f"{tag}-stats-{index.split}.json")


def compute_stats(root_or_index: str, split: Optional[str] = "train",
                  fields: Sequence[str] = ("motion",)) -> Dict[str, Dict[str, object]]:
    """{field: {"mean": (C,) float64, "std": (C,) float64, "frames": N}} (no cache)."""
    for f in fields:
        if f not in FRAME_FIELDS:
            raise ValueError(f"fields: {f} is not a per-frame field "
                             f"(known: {', '.join(FRAME_FIELDS)})")
    index = load_index(root_or_index, split)
    members = [FRAME_FIELDS[f] for f in fields]
    acc = {f: [0, None, None] for f in fields}  # n, mean, M2
    for shard in index.shards:
        for sample in iter_samples(shard.path, shard.url, members):
            for f, m in zip(fields, members):
                if m not in sample:
                    raise ValueError(f"{shard.path}: sample {sample['__key__']} has no {m}")
                x = np.asarray(sample[m], dtype=np.float64)
                x = x.reshape(x.shape[0], -1)
                nb = x.shape[0]
                if nb == 0:
                    continue
                mb = x.mean(axis=0)
                m2b = ((x - mb) ** 2).sum(axis=0)
                n, mean, m2 = acc[f]
                if mean is None:
                    acc[f] = [nb, mb, m2b]
                    continue
                if mean.shape != mb.shape:
                    raise ValueError(f"{shard.path}: sample {sample['__key__']}: {m} has "
                                     f"{mb.shape[0]} channels, earlier samples {mean.shape[0]}")
                tot = n + nb
                delta = mb - mean
                acc[f] = [tot, mean + delta * (nb / tot), m2 + m2b + delta ** 2 * (n * nb / tot)]
    out = {}
    for f in fields:
        n, mean, m2 = acc[f]
        if not n:
            raise ValueError(f"{index.path}: no frames of {f} in split '{index.split}'")
        out[f] = {"mean": mean, "std": np.sqrt(m2 / n), "frames": int(n)}
    return out


def _to_json(stats):
    return {k: {"mean": v["mean"].tolist(), "std": v["std"].tolist(), "frames": v["frames"]}
            for k, v in stats.items()}


def _from_json(doc):
    return {k: {"mean": np.array(v["mean"], dtype=np.float64),
                "std": np.array(v["std"], dtype=np.float64), "frames": int(v["frames"])}
            for k, v in doc.items()}


def corpus_stats(root_or_index: str, split: Optional[str] = "train",
                 fields: Sequence[str] = ("motion",), cache: bool = True
                 ) -> Dict[str, Dict[str, object]]:
    """compute_stats, cached (see the module doc); `cache=False` always recomputes. One cache
    file per split holds every field asked for so far; only missing fields are computed."""
    fields = tuple(fields)
    index = load_index(root_or_index, split)
    fp = _fingerprint(index)
    cached = {}
    if cache:
        for path in _cache_paths(index):
            try:
                with open(path) as f:
                    doc = json.load(f)
            except (OSError, ValueError):
                continue
            if doc.get("fingerprint") == fp:
                cached = _from_json(doc.get("fields", {}))
                break
    missing = [f for f in fields if f not in cached]
    if missing:
        cached.update(compute_stats(index.path, index.split, missing))
        if cache:
            _write_cache(index, fp, cached)
    return {f: cached[f] for f in fields}


def _write_cache(index, fp, stats) -> None:
    doc = {"fingerprint": fp, "split": index.split, "index": os.path.basename(index.path),
           "fields": _to_json(stats)}
    for path in _cache_paths(index):
        tmp = f"{path}.tmp{os.getpid()}"
        try:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            with open(tmp, "w") as f:
                json.dump(doc, f, indent=1)
                f.write("\n")
            os.replace(tmp, path)  # atomic: a reader never sees half a file
            return
        except OSError:
            try:
                os.remove(tmp)
            except OSError:
                pass


def normalize(x, stats_field: Dict[str, object], eps: float = 1e-6):
    """(x - mean) / max(std, eps), channels last; numpy arrays or torch tensors."""
    mean = np.asarray(stats_field["mean"], dtype=np.float32)
    std = np.maximum(np.asarray(stats_field["std"], dtype=np.float32), eps)
    if hasattr(x, "new_tensor"):  # torch
        return (x - x.new_tensor(mean)) / x.new_tensor(std)
    return (x - mean) / std


def denormalize(x, stats_field: Dict[str, object], eps: float = 1e-6):
    """The inverse of normalize."""
    mean = np.asarray(stats_field["mean"], dtype=np.float32)
    std = np.maximum(np.asarray(stats_field["std"], dtype=np.float32), eps)
    if hasattr(x, "new_tensor"):
        return x * x.new_tensor(std) + x.new_tensor(mean)
    return x * std + mean
