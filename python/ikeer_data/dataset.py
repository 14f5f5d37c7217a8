"""ShardDataset: training windows over a run's shards, split across workers and ranks.

    ds = ShardDataset("OUT", "train", window_s=2.0, hop_s=1.0, shuffle=True, seed=0)
    loader = torch.utils.data.DataLoader(ds, batch_size=32, num_workers=4)
    for epoch in range(10):
        ds.set_epoch(epoch)
        for batch in loader: ...   # batch["motion"] (32, 60, 38), batch["mel"] (32, 60, 80), ...

With torch installed it is a `torch.utils.data.IterableDataset`; without, iterate it directly
(plain numpy arrays; `batches()` stacks them).

Contract (what the tests check):
  - every window of the split is yielded exactly once per epoch over all readers, a reader being
    one DataLoader worker of one torch.distributed rank (or the process itself);
  - shards, not windows, are split: epoch e's shard order is a permutation drawn from
    (seed, e), and reader r of R takes shards r, r + R, r + 2R, ... of it; a reader with no
    shard yields nothing (a warning says so), so write at least as many shards as readers;
  - windows are shuffled within a reader by a buffer of `shuffle_buffer` windows (larger than
    the windows of a few samples mixes better) drawn from (seed, e, r) (numpy's PCG64): the
    same seed, epoch, readers and files give the same windows in the same order on any machine
    with the same numpy;
  - windows come from one sample each (see windows.py): they never cross a sample's ends, and
    each carries `__key__` (the sample), `__url__` (its shard), `start` (frame in the sample),
    `frame_offset` / `time_offset_s` (in the source sequence).
Ranks may get different numbers of windows (shards differ in size); a DDP loop that needs equal
step counts per rank should stop every rank at the smallest count (or use torch's `Join`).
"""

import os
import warnings
from typing import Dict, Iterator, List, Optional, Sequence, Tuple

import numpy as np

from .index import Shard, ShardIndex, load_index
from .shard_reader import iter_samples
from .windows import ALL_FIELDS, SampleWindows, frames_of, members_for, window_starts

_torch = None
if os.environ.get("IKEER_DATA_NO_TORCH", "") in ("", "0"):
    try:
        import torch as _torch  # noqa: F401
        import torch.utils.data  # noqa: F401 - makes _torch.utils.data available
    except ImportError:
        _torch = None

HAVE_TORCH = _torch is not None
_Base = _torch.utils.data.IterableDataset if HAVE_TORCH else object

DEFAULT_FIELDS = ("motion", "mel", "audio", "contacts")


def _distributed_rank() -> Tuple[int, int]:
    """torch.distributed's rank and world size when initialised, else the RANK / WORLD_SIZE
    environment variables torchrun and Slurm launchers set (webdataset reads the same), else
    (0, 1)."""
    if HAVE_TORCH and _torch.distributed.is_available() and _torch.distributed.is_initialized():
        return _torch.distributed.get_rank(), _torch.distributed.get_world_size()
    try:
        rank, world = int(os.environ["RANK"]), int(os.environ["WORLD_SIZE"])
    except (KeyError, ValueError):
        return 0, 1
    if not 0 <= rank < world:
        raise ValueError(f"RANK={rank} is not in [0, WORLD_SIZE={world})")
    return rank, world


def _worker() -> Tuple[int, int]:
    if HAVE_TORCH:
        info = _torch.utils.data.get_worker_info()
        if info is not None:
            return info.id, info.num_workers
    return 0, 1


class ShardDataset(_Base):
    """Windows of `window_s` seconds every `hop_s` seconds (default: window_s, no overlap) of
    every sample of a split.

    root_or_index: a run's output folder (then `split` picks `{split}.index.json`) or the path
      of an index file.
    fields: any of motion, dof, root_pos, root_quat, contacts, mel (per frame) and audio (the
      window's raw 16 kHz span); see windows.py for the alignment.
    rank / world_size: default torch.distributed's when it is initialised, else the RANK and
      WORLD_SIZE environment variables, else 0 / 1 -- read here, in the main process, so
      DataLoader workers started by spawn see them too.
    worker_id / num_workers: default the DataLoader worker's (torch), else 0 / 1; set them to
      split the shards among processes of your own.
    """

    def __init__(self, root_or_index: str, split: Optional[str] = "train",
                 window_s: float = 2.0, hop_s: Optional[float] = None,
                 fields: Sequence[str] = DEFAULT_FIELDS, shuffle: bool = True, seed: int = 0,
                 shuffle_buffer: int = 1000, rank: Optional[int] = None,
                 world_size: Optional[int] = None, worker_id: Optional[int] = None,
                 num_workers: Optional[int] = None):
        if HAVE_TORCH:
            super().__init__()
        unknown = [f for f in fields if f not in ALL_FIELDS]
        if unknown or not fields:
            raise ValueError(f"fields: unknown {unknown} (known: {', '.join(ALL_FIELDS)})")
        if len(set(fields)) != len(fields):
            raise ValueError(f"fields: {list(fields)} has duplicates")
        hop_s = window_s if hop_s is None else hop_s
        if not window_s > 0 or not hop_s > 0:
            raise ValueError(f"window_s ({window_s}) and hop_s ({hop_s}) must be positive")
        if int(seed) < 0:
            raise ValueError(f"seed ({seed}) must be >= 0")
        if shuffle_buffer < 1:
            raise ValueError(f"shuffle_buffer ({shuffle_buffer}) must be at least 1")
        if (rank is None) != (world_size is None):
            raise ValueError("give both rank and world_size, or neither")
        if rank is not None and not 0 <= rank < world_size:
            raise ValueError(f"rank {rank} is not in [0, {world_size})")
        if (worker_id is None) != (num_workers is None):
            raise ValueError("give both worker_id and num_workers, or neither")
        if worker_id is not None and not 0 <= worker_id < num_workers:
            raise ValueError(f"worker_id {worker_id} is not in [0, {num_workers})")
        self.index: ShardIndex = load_index(root_or_index, split)
        self.split = self.index.split
        self.window_s = float(window_s)
        self.hop_s = float(hop_s)
        self.fields = tuple(fields)
        self.shuffle = bool(shuffle)
        self.seed = int(seed)
        self.shuffle_buffer = int(shuffle_buffer)
        self.epoch = 0
        if rank is None:
            rank, world_size = _distributed_rank()
        self.rank, self.world_size = int(rank), int(world_size)
        self._worker_id = worker_id
        self._num_workers = num_workers
        self._members = members_for(self.fields)

    def set_epoch(self, epoch: int) -> None:
        """Chooses the epoch whose order the next iteration follows (call before each epoch,
        as with DistributedSampler). DataLoader workers get a copy of the dataset when they
        start, so leave `persistent_workers` False (the default): persistent workers keep the
        epoch they started with."""
        self.epoch = int(epoch)

    def reader(self) -> Tuple[int, int]:
        """(this reader, readers) = (rank * workers + worker, world_size * workers)."""
        rank, world = self.rank, self.world_size
        worker, workers = ((self._worker_id, self._num_workers) if self._worker_id is not None
                           else _worker())
        return rank * workers + worker, world * workers

    def shard_order(self, epoch: Optional[int] = None) -> List[Shard]:
        """All shards of the split in epoch `epoch`'s order."""
        epoch = self.epoch if epoch is None else epoch
        shards = list(self.index.shards)
        if self.shuffle:
            perm = np.random.default_rng([self.seed, epoch]).permutation(len(shards))
            shards = [shards[i] for i in perm]
        return shards

    def shards_for(self, reader: int, readers: int, epoch: Optional[int] = None) -> List[Shard]:
        return self.shard_order(epoch)[reader::readers]

    def _samples(self, shards: List[Shard]) -> Iterator[SampleWindows]:
        for shard in shards:
            n = 0
            for sample in iter_samples(shard.path, shard.url, self._members):
                n += 1
                yield SampleWindows(sample, self.fields, self.window_s, self.hop_s)
            if n != shard.nsamples:
                raise ValueError(f"{shard.path}: {n} samples, the index "
                                 f"{self.index.path} says {shard.nsamples}")

    def __iter__(self) -> Iterator[Dict[str, object]]:
        reader, readers = self.reader()
        shards = self.shards_for(reader, readers)
        if readers > len(self.index.shards) and reader == len(self.index.shards):
            warnings.warn(f"{self.index.path}: {readers} readers for {len(self.index.shards)} "
                          f"shards: {readers - len(self.index.shards)} reader(s) get none",
                          stacklevel=2)
        if not self.shuffle:
            for sw in self._samples(shards):
                for s in sw.starts():
                    yield sw.window_at(s)
            return
        rng = np.random.default_rng([self.seed, self.epoch, reader])
        buffer: List[Tuple[SampleWindows, int]] = []
        for sw in self._samples(shards):
            for s in sw.starts():
                buffer.append((sw, s))
                if len(buffer) >= self.shuffle_buffer:
                    i = int(rng.integers(len(buffer)))
                    buffer[i], buffer[-1] = buffer[-1], buffer[i]
                    w, start = buffer.pop()
                    yield w.window_at(start)
        for i in rng.permutation(len(buffer)):
            w, start = buffer[i]
            yield w.window_at(start)

    def num_windows(self) -> int:
        """Windows of one epoch over all readers (reads only the samples' metadata)."""
        total = 0
        for shard in self.index.shards:
            for sample in iter_samples(shard.path, shard.url, ["json"]):
                meta = sample.get("json")
                if not isinstance(meta, dict):
                    raise ValueError(f"{shard.path}: sample {sample['__key__']} has no metadata")
                fps = float(meta["fps"])
                total += len(window_starts(int(meta["frames"]), frames_of(self.window_s, fps),
                                           frames_of(self.hop_s, fps)))
        return total


def batches(windows, batch_size: int, drop_last: bool = False) -> Iterator[Dict[str, object]]:
    """Stacks windows into batches without torch: arrays -> (B, ...) arrays, the rest -> lists."""
    if batch_size < 1:
        raise ValueError(f"batch_size ({batch_size}) must be at least 1")
    chunk: List[Dict[str, object]] = []

    def collate(items):
        out = {}
        for k in items[0]:
            vals = [it[k] for it in items]
            out[k] = np.stack(vals) if isinstance(vals[0], np.ndarray) else vals
        return out

    for w in windows:
        chunk.append(w)
        if len(chunk) == batch_size:
            yield collate(chunk)
            chunk = []
    if chunk and not drop_last:
        yield collate(chunk)
