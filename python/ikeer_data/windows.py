"""Fixed-length training windows cut from one shard sample, never across its ends.

A sample of T motion frames at `fps` gives the windows starting at frames 0, H, 2H, ... with
start + W <= T (W = round(window_s * fps), H = round(hop_s * fps)); the last T - W mod H frames
may be in no window, and a sample shorter than W gives none. A trimmed sequence's pieces are
separate samples (`<id>_partNN`), so a window never spans a cut either.

Alignment (the shard's own conventions, README "Shard samples"): motion, dof, root, contacts and
mel rows are frames, so a window is rows [s, s + W) of each. The sample's audio starts at the
sample's first frame, i.e. at source sample round(F * rate / fps) with F = frame_offset of the
sample in its source; the window's audio is the span from round((F + s) * rate / fps) of length
round(W * rate / fps) (one fixed length so windows batch), zero-padded past the audio's end.
"""

from typing import Dict, List

import numpy as np

# Per-frame fields of a sample: field -> shard member.
FRAME_FIELDS = {
    "motion": "motion.npy",
    "dof": "dof.npy",
    "root_pos": "root_pos.npy",
    "root_quat": "root_quat.npy",
    "contacts": "contacts.npy",
    "mel": "mel.npy",
}
AUDIO_FIELD = "audio"
ALL_FIELDS = tuple(FRAME_FIELDS) + (AUDIO_FIELD,)


def frame_sample(frame: int, rate: int, fps: float) -> int:
    """The audio sample frame `frame` starts at: round(frame * rate / fps), halves away from 0
    (the C++ side's std::llround of the same product)."""
    x = frame * rate / fps
    return int(np.floor(x + 0.5)) if x >= 0 else -int(np.floor(-x + 0.5))


def frames_of(seconds: float, fps: float) -> int:
    return int(np.floor(seconds * fps + 0.5))


def window_starts(frames: int, window: int, hop: int) -> List[int]:
    """Start frames of the windows of a `frames`-long sample (none if it is shorter)."""
    if window < 1 or hop < 1:
        raise ValueError(f"window ({window}) and hop ({hop}) must be at least one frame")
    return list(range(0, frames - window + 1, hop)) if frames >= window else []


def members_for(fields) -> List[str]:
    """Shard members to read for the requested window fields (the metadata always)."""
    members = ["json"]
    for f in fields:
        members.append(FRAME_FIELDS[f] if f in FRAME_FIELDS else "audio.wav")
    return members


class SampleWindows:
    """One decoded sample and how to cut its windows."""

    def __init__(self, sample: Dict[str, object], fields, window_s: float, hop_s: float):
        self.key = sample["__key__"]
        self.url = sample["__url__"]
        where = f"{self.url}: sample {self.key}"
        meta = sample.get("json")
        if not isinstance(meta, dict):
            raise ValueError(f"{where}: no .json metadata member")
        self.meta = meta
        self.fps = float(meta["fps"])
        self.frames = int(meta["frames"])
        self.frame_offset = int(meta.get("frame_offset", 0))
        self.window = frames_of(window_s, self.fps)
        self.hop = frames_of(hop_s, self.fps)
        if self.window < 1 or self.hop < 1:
            raise ValueError(f"{where}: window_s {window_s} / hop_s {hop_s} are "
                             f"{self.window} / {self.hop} frames at {self.fps} fps (need >= 1)")
        self.arrays = {}
        for f in fields:
            if f == AUDIO_FIELD:
                if "audio.wav" not in sample:
                    raise ValueError(f"{where}: no audio.wav member (the run wrote no audio); "
                                     "leave 'audio' out of fields")
                audio, rate = sample["audio.wav"]
                if audio.ndim != 1:
                    audio = audio.mean(axis=1).astype(np.float32)
                self.rate = int(rate)
                self.arrays[f] = audio
                continue
            member = FRAME_FIELDS[f]
            arr = sample.get(member)
            if arr is None:
                raise ValueError(f"{where}: no {member} member")
            if arr.shape[0] != self.frames:
                raise ValueError(f"{where}: {member} has {arr.shape[0]} rows, the metadata says "
                                 f"{self.frames} frames")
            self.arrays[f] = arr
        if AUDIO_FIELD in self.arrays:
            self.audio_origin = frame_sample(self.frame_offset, self.rate, self.fps)
            self.audio_len = frame_sample(self.window, self.rate, self.fps)

    def starts(self) -> List[int]:
        return window_starts(self.frames, self.window, self.hop)

    def window_at(self, start: int) -> Dict[str, object]:
        """The window starting at frame `start` of this sample (copies, safe to modify)."""
        end = start + self.window
        out = {
            "__key__": self.key,
            "__url__": self.url,
            "start": start,  # frame of the window in the sample
            "frame_offset": self.frame_offset + start,  # frame of the window in the source
            "time_offset_s": (self.frame_offset + start) / self.fps,
        }
        for f, arr in self.arrays.items():
            if f == AUDIO_FIELD:
                a0 = frame_sample(self.frame_offset + start, self.rate, self.fps) - \
                    self.audio_origin
                span = np.zeros(self.audio_len, dtype=np.float32)
                piece = arr[a0:a0 + self.audio_len]
                span[: len(piece)] = piece
                out[f] = span
            else:
                out[f] = np.array(arr[start:end])
        return out
