"""Samples of one WebDataset shard, read with tarfile and numpy only.

WebDataset's conventions, which `ikeer run` follows and this reader relies on:
  - a shard is a plain (uncompressed) POSIX tar;
  - a member `dir/key.ext.ext2` belongs to the sample `dir/key` (the key ends at the first dot of
    the file name) and `ext.ext2` names the field; a sample's members are consecutive;
  - fields decode by their last extension: `.npy` (numpy, never pickles), `.json`, `.wav`.
So `webdataset.WebDataset(urls).decode()` yields the same `__key__`s and fields
(`motion.npy`, `mel.npy`, `json`, ...) as `iter_samples` here.
"""

import io
import json
import os
import tarfile
from typing import Dict, Iterable, Iterator, Optional, Tuple

import numpy as np


def split_member_name(name: str) -> Tuple[str, str]:
    """`dir/key.ext` -> (`dir/key`, `ext`), webdataset's rule (the key ends at the first dot)."""
    folder, base = os.path.split(name)
    if "." not in base:
        return name, ""
    stem, ext = base.split(".", 1)
    return (os.path.join(folder, stem) if folder else stem), ext


def decode_npy(data: bytes, where: str) -> np.ndarray:
    try:
        return np.load(io.BytesIO(data), allow_pickle=False)
    except Exception as e:  # noqa: BLE001 - any decoding problem is the file's
        raise ValueError(f"{where}: not a readable .npy ({e})") from None


def decode_wav(data: bytes, where: str) -> Tuple[np.ndarray, int]:
    """A mono or multi-channel RIFF WAV -> (float32 samples (n,) or (n, channels), rate).

    Python's `wave` module reads only integer PCM; ikeer writes 32-bit float (format tag 3).
    Integer PCM (8/16/32-bit) is scaled to [-1, 1).
    """
    if len(data) < 12 or data[:4] != b"RIFF" or data[8:12] != b"WAVE":
        raise ValueError(f"{where}: not a RIFF/WAVE file")
    pos, fmt, payload = 12, None, None
    while pos + 8 <= len(data):
        cid = data[pos:pos + 4]
        size = int.from_bytes(data[pos + 4:pos + 8], "little")
        body = data[pos + 8:pos + 8 + size]
        if cid == b"fmt ":
            fmt = body
        elif cid == b"data":
            payload = body
        pos += 8 + size + (size & 1)
    if fmt is None or len(fmt) < 16 or payload is None:
        raise ValueError(f"{where}: WAV without fmt or data chunk")
    tag = int.from_bytes(fmt[0:2], "little")
    channels = int.from_bytes(fmt[2:4], "little")
    rate = int.from_bytes(fmt[4:8], "little")
    bits = int.from_bytes(fmt[14:16], "little")
    if tag == 0xFFFE and len(fmt) >= 26:  # WAVE_FORMAT_EXTENSIBLE: the subformat's first word
        tag = int.from_bytes(fmt[24:26], "little")
    if channels < 1:
        raise ValueError(f"{where}: WAV with {channels} channels")
    if tag == 3 and bits == 32:
        x = np.frombuffer(payload, dtype="<f4", count=len(payload) // 4).astype(np.float32)
    elif tag == 3 and bits == 64:
        x = np.frombuffer(payload, dtype="<f8", count=len(payload) // 8).astype(np.float32)
    elif tag == 1 and bits == 16:
        x = np.frombuffer(payload, dtype="<i2", count=len(payload) // 2) / np.float32(32768)
    elif tag == 1 and bits == 32:
        x = np.frombuffer(payload, dtype="<i4", count=len(payload) // 4) / np.float32(2**31)
    elif tag == 1 and bits == 8:
        x = (np.frombuffer(payload, dtype=np.uint8).astype(np.float32) - 128) / 128
    else:
        raise ValueError(f"{where}: unsupported WAV encoding (format {tag}, {bits} bits)")
    x = x.astype(np.float32, copy=False)
    n = len(x) // channels
    x = x[: n * channels]
    return (x if channels == 1 else x.reshape(n, channels)), rate


def decode_member(ext: str, data: bytes, where: str):
    """Decodes a field by its last extension; other fields stay bytes."""
    last = ext.rsplit(".", 1)[-1]
    if last == "npy":
        return decode_npy(data, where)
    if last == "json":
        try:
            return json.loads(data.decode("utf-8"))
        except (UnicodeDecodeError, json.JSONDecodeError) as e:
            raise ValueError(f"{where}: not JSON ({e})") from None
    if last == "wav":
        return decode_wav(data, where)
    return data


def iter_samples(path: str, url: Optional[str] = None,
                 fields: Optional[Iterable[str]] = None,
                 decode: bool = True) -> Iterator[Dict[str, object]]:
    """Yields the shard's samples in file order, webdataset-style:
    {"__key__": key, "__url__": url, "motion.npy": array, "json": dict, ...}.

    `fields` (member extensions such as "motion.npy") limits what is read; the others are skipped
    without reading their data. A damaged tar raises ValueError naming the file.
    """
    url = url if url is not None else path
    wanted = set(fields) if fields is not None else None
    current: Optional[Dict[str, object]] = None
    seen = set()
    try:
        with tarfile.open(path, mode="r:") as tar:
            for member in tar:
                if not member.isfile():
                    continue
                key, ext = split_member_name(member.name)
                if current is not None and current["__key__"] != key:
                    yield current
                    current = None
                if current is None:
                    if key in seen:
                        raise ValueError(f"{path}: the members of sample {key} are not "
                                         "consecutive (or the key appears twice)")
                    seen.add(key)
                    current = {"__key__": key, "__url__": url}
                if ext in current:
                    raise ValueError(f"{path}: member {member.name} appears twice")
                if wanted is not None and ext not in wanted:
                    continue
                f = tar.extractfile(member)
                data = f.read() if f is not None else b""
                where = f"{path}: {member.name}"
                current[ext] = decode_member(ext, data, where) if decode else data
    except tarfile.TarError as e:
        raise ValueError(f"{path}: not a readable tar shard ({e})") from None
    if current is not None:
        yield current
