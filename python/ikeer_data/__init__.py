"""ikeer_data: training windows from the WebDataset shards an `ikeer run` writes.

    from ikeer_data import ShardDataset, corpus_stats
    ds = ShardDataset("OUT", "train", window_s=2.0, hop_s=1.0, seed=0)
    stats = corpus_stats("OUT", "train")          # per-channel mean/std of `motion`, cached

Modules: index (the wids index), shard_reader (tar + numpy, webdataset conventions), windows
(cutting and aligning windows), dataset (ShardDataset), stats (corpus statistics), motion (the
38-channel representation back to a trajectory), robot (joint order, URDF limits and checks).
numpy is the only dependency; with torch, ShardDataset is a torch IterableDataset.
"""

from .dataset import DEFAULT_FIELDS, HAVE_TORCH, ShardDataset, batches
from .index import ShardIndex, available_splits, load_index
from .motion import (matrix_to_quat_xyzw, matrix_to_rot6d, motion_to_trajectory,
                     quat_xyzw_to_matrix, rot6d_to_matrix, split_motion)
from .robot import RobotLimits
from .shard_reader import decode_wav, iter_samples, split_member_name
from .stats import compute_stats, corpus_stats, denormalize, normalize
from .windows import ALL_FIELDS, frame_sample, window_starts

__version__ = "0.1.0"
__all__ = [
    "ALL_FIELDS", "DEFAULT_FIELDS", "HAVE_TORCH", "RobotLimits", "ShardDataset", "ShardIndex",
    "available_splits", "batches", "compute_stats", "corpus_stats", "decode_wav", "denormalize",
    "frame_sample", "iter_samples", "load_index", "matrix_to_quat_xyzw", "matrix_to_rot6d",
    "motion_to_trajectory", "normalize", "quat_xyzw_to_matrix", "rot6d_to_matrix",
    "split_member_name", "split_motion", "window_starts",
]
