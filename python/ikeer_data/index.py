"""The wids shard index of a run: which shards hold a split, and how many samples each.

`ikeer run` writes one `OUT/{split}.index.json` per split (webdataset's wids format):

    {"__kind__": "wids-shard-index-v1", "wids_version": 1, "name": "train",
     "shardlist": [{"url": "shards/train-000-00000.tar", "nsamples": 3}, ...]}

Shard URLs are relative to the index file's folder (wids resolves them the same way), so a run
folder can be moved or copied as a whole.
"""

import glob
import json
import os
from dataclasses import dataclass
from typing import List, Optional

INDEX_KIND = "wids-shard-index-v1"


@dataclass(frozen=True)
class Shard:
    url: str  # as written in the index (relative to the index's folder)
    path: str  # absolute path of the tar
    nsamples: int


@dataclass(frozen=True)
class ShardIndex:
    path: str  # the index file
    split: str
    shards: List[Shard]

    @property
    def root(self) -> str:
        """The folder the shard URLs are relative to (the run's output folder)."""
        return os.path.dirname(self.path)

    @property
    def nsamples(self) -> int:
        return sum(s.nsamples for s in self.shards)


def available_splits(root: str) -> List[str]:
    """The splits a run folder has an index for, sorted."""
    names = glob.glob(os.path.join(glob.escape(root), "*.index.json"))
    return sorted(os.path.basename(n)[: -len(".index.json")] for n in names)


def resolve_index_path(root_or_index: str, split: Optional[str]) -> str:
    """`OUT` + split -> `OUT/{split}.index.json`; a path to an index file is taken as it is."""
    if os.path.isdir(root_or_index):
        if not split:
            raise ValueError(f"{root_or_index}: a run folder needs a split "
                             f"(available: {', '.join(available_splits(root_or_index)) or 'none'})")
        path = os.path.join(root_or_index, f"{split}.index.json")
        if not os.path.isfile(path):
            raise FileNotFoundError(
                f"{path}: no index for split '{split}' (available: "
                f"{', '.join(available_splits(root_or_index)) or 'none'}; did the run finish "
                f"or `ikeer merge` run?)")
        return path
    if not os.path.isfile(root_or_index):
        raise FileNotFoundError(f"{root_or_index}: neither a run folder nor an index file")
    return root_or_index


def load_index(root_or_index: str, split: Optional[str] = None) -> ShardIndex:
    """Reads and checks a wids index; raises ValueError naming the file and the problem."""
    path = os.path.abspath(resolve_index_path(root_or_index, split))
    try:
        with open(path, "rb") as f:
            doc = json.loads(f.read().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise ValueError(f"{path}: not a JSON shard index ({e})") from None
    if not isinstance(doc, dict) or doc.get("__kind__") != INDEX_KIND:
        raise ValueError(f"{path}: __kind__ is not '{INDEX_KIND}'")
    name = doc.get("name", split)
    if split and name != split:
        raise ValueError(f"{path}: index of split '{name}', asked for '{split}'")
    entries = doc.get("shardlist")
    if not isinstance(entries, list):
        raise ValueError(f"{path}: shardlist is missing or not a list")
    base = os.path.dirname(path)
    shards = []
    for i, e in enumerate(entries):
        if not isinstance(e, dict) or not isinstance(e.get("url"), str):
            raise ValueError(f"{path}: shardlist[{i}] has no url")
        n = e.get("nsamples")
        if not isinstance(n, int) or n < 0:
            raise ValueError(f"{path}: shardlist[{i}] ({e['url']}): nsamples is not a count")
        shards.append(Shard(e["url"], os.path.normpath(os.path.join(base, e["url"])), n))
    return ShardIndex(path, name, shards)
