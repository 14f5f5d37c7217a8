"""The `motion` representation [r6 (6) | q (29) | p_WR (3)] back to a robot trajectory.

r6 is the first two columns of R_WR, ordered R[0,0] R[1,0] R[2,0] R[0,1] R[1,1] R[2,1]
(Zhou et al., CVPR 2019); a network's output is generally not orthonormal, so R_WR is recovered
by Gram-Schmidt (the paper's mapping): b1 = a1/|a1|, b2 = the part of a2 orthogonal to b1,
normalised, b3 = b1 x b2. Quaternions are (x, y, z, w) with w >= 0, as in the shards.
"""

from typing import Dict

import numpy as np


def split_motion(motion: np.ndarray, dofs: int = 29) -> Dict[str, np.ndarray]:
    """(..., 6 + dofs + 3) -> {"r6": (..., 6), "dof": (..., dofs), "root_pos": (..., 3)}."""
    motion = np.asarray(motion)
    if motion.shape[-1] != 6 + dofs + 3:
        raise ValueError(f"motion has {motion.shape[-1]} channels, expected {6 + dofs + 3}")
    return {"r6": motion[..., :6], "dof": motion[..., 6:6 + dofs],
            "root_pos": motion[..., 6 + dofs:]}


def rot6d_to_matrix(r6: np.ndarray) -> np.ndarray:
    """(..., 6) -> (..., 3, 3) rotation matrices (Gram-Schmidt of the two columns)."""
    r6 = np.asarray(r6, dtype=np.float64)
    a1, a2 = r6[..., 0:3], r6[..., 3:6]
    b1 = a1 / np.linalg.norm(a1, axis=-1, keepdims=True)
    b2 = a2 - (b1 * a2).sum(axis=-1, keepdims=True) * b1
    b2 = b2 / np.linalg.norm(b2, axis=-1, keepdims=True)
    b3 = np.cross(b1, b2)
    return np.stack([b1, b2, b3], axis=-1)  # columns


def matrix_to_rot6d(R: np.ndarray) -> np.ndarray:
    R = np.asarray(R)
    return np.concatenate([R[..., :, 0], R[..., :, 1]], axis=-1)


def quat_xyzw_to_matrix(q: np.ndarray) -> np.ndarray:
    q = np.asarray(q, dtype=np.float64)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    x, y, z, w = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)], -1),
        np.stack([2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)], -1),
        np.stack([2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)], -1)], -2)


def matrix_to_quat_xyzw(R: np.ndarray) -> np.ndarray:
    """(..., 3, 3) -> (..., 4) (x, y, z, w), w >= 0 (Shepperd's method, stable for any R)."""
    R = np.asarray(R, dtype=np.float64)
    shape = R.shape[:-2]
    R = R.reshape(-1, 3, 3)
    out = np.empty((R.shape[0], 4))
    tr = np.trace(R, axis1=1, axis2=2)
    for i, (m, t) in enumerate(zip(R, tr)):
        k = int(np.argmax([t, m[0, 0], m[1, 1], m[2, 2]]))
        if k == 0:
            s = 2 * np.sqrt(1 + t)
            q = [(m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s, s / 4]
        elif k == 1:
            s = 2 * np.sqrt(1 + m[0, 0] - m[1, 1] - m[2, 2])
            q = [s / 4, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s, (m[2, 1] - m[1, 2]) / s]
        elif k == 2:
            s = 2 * np.sqrt(1 + m[1, 1] - m[0, 0] - m[2, 2])
            q = [(m[0, 1] + m[1, 0]) / s, s / 4, (m[1, 2] + m[2, 1]) / s, (m[0, 2] - m[2, 0]) / s]
        else:
            s = 2 * np.sqrt(1 + m[2, 2] - m[0, 0] - m[1, 1])
            q = [(m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, s / 4, (m[1, 0] - m[0, 1]) / s]
        q = np.array(q)
        out[i] = -q if q[3] < 0 else q
    return out.reshape(shape + (4,))


def motion_to_trajectory(motion: np.ndarray, dofs: int = 29) -> Dict[str, np.ndarray]:
    """A motion window (T, 38) -> {"R_WR" (T,3,3), "root_quat" (T,4) xyzw, "dof" (T,29),
    "root_pos" (T,3)}: the members a shard sample stores beside `motion`."""
    parts = split_motion(motion, dofs)
    R = rot6d_to_matrix(parts["r6"])
    return {"R_WR": R, "root_quat": matrix_to_quat_xyzw(R),
            "dof": np.asarray(parts["dof"], dtype=np.float64),
            "root_pos": np.asarray(parts["root_pos"], dtype=np.float64)}
