// numpy-written AMASS-layout fixtures for tests: a known motion as a BEAT2 (Y-up) file and as
// AMASS SMPL-X and SMPL+H files (Z-up, each with the quirks real releases have: Fortran order,
// big-endian, bytes gender, float rates, object and extra members), plus broken files.
// Run with testing::RunPython(kAmassFixturesPy, "<out dir> <J0 x y z>") where J0 is the rest
// pelvis of the skeleton the FK will use; it prints "fixtures ok".
#pragma once

namespace ikeer::testing {

// argv: out dir, J0 (x y z) of the neutral skeleton's pelvis.
inline constexpr char kAmassFixturesPy[] = R"PY(
import sys, os
import numpy as np
out = sys.argv[1]
J0 = np.array([float(v) for v in sys.argv[2:5]])
P = lambda n: os.path.join(out, n)
rng = np.random.default_rng(3)

def rot(w):
    t = np.linalg.norm(w)
    if t == 0: return np.eye(3)
    k = w / t; K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(t) * K + (1 - np.cos(t)) * K @ K
def aa(R):
    t = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    if t < 1e-12: return np.zeros(3)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    return t * v / (2 * np.sin(t))

T = 4
# The BEAT2 (Y-up) motion: a yawed, stepping subject; frame 0 is the rest pose at the origin.
poses = np.zeros((T, 165))
trans = np.zeros((T, 3))
for t in range(1, T):
    poses[t, 0:3] = [0.1 * t, 0.6 * t, -0.05 * t]   # root
    poses[t, 3 * 4:3 * 4 + 3] = [0.5 * t, 0, 0]       # left_knee
    poses[t, 3 * 19:3 * 19 + 3] = [0, 0.3, -0.4 * t]  # right_elbow
    poses[t, 3 * 16:3 * 16 + 3] = [0, 0, -0.6]        # left_shoulder
    poses[t, 75:165] = 0.1 * rng.standard_normal(90)  # hands (jaw and eyes stay zero)
    trans[t] = [0.05 * t, 0.02 * t, -0.1 * t]
np.savez(P('beat2.npz'), poses=poses, trans=trans, betas=np.zeros(300),
         mocap_frame_rate=np.array(60), model=np.array('smplx2020'), gender=np.array('neutral'))

# The same motion in AMASS's Z-up world: R_ZY = Rx(+90 deg) maps Y-up to Z-up; the root turns
# with the world and trans follows from p = R0 (x - J0) + J0 + trans.
R_ZY = rot(np.array([np.pi / 2, 0, 0]))
zposes = poses.copy()
ztrans = np.zeros_like(trans)
for t in range(T):
    zposes[t, 0:3] = aa(R_ZY @ rot(poses[t, 0:3]))
    ztrans[t] = R_ZY @ (J0 + trans[t]) - J0
smplh = np.concatenate([zposes[:, :66], zposes[:, 75:]], axis=1)
assert smplh.shape == (T, 156)
np.savez(P('amass_smplx.npz'), poses=np.asfortranarray(zposes.astype('<f8')), trans=ztrans,
         betas=np.zeros(16), gender=np.array('male'), mocap_frame_rate=np.array(60),
         surface_model_type=np.array('smplx'), mocap_time_length=np.array(T / 60.0),
         markers_latent_vids=np.array([{'C7': 3832}], dtype=object),
         pose_jaw=np.asfortranarray(np.zeros((T, 3), np.float16)))
np.savez_compressed(P('amass_smplh.npz'), poses=smplh.astype('>f8'), trans=ztrans,
                    betas=np.zeros(10), gender=np.array(b'female'),
                    mocap_framerate=np.array(60.0000458),
                    dmpls=np.asfortranarray(np.zeros((T, 8))))
# Broken files: each still-invalid case with its clear error.
base = dict(poses=smplh, trans=ztrans, gender=np.array(b'female'), mocap_framerate=np.array(60.0))
def bad(name, **changes):
    d = dict(base); d.update(changes)
    d = {k: v for k, v in d.items() if v is not None}
    np.savez(P(name), **d)
bad('width.npz', poses=np.zeros((T, 100)))
bad('pickled_gender.npz', gender=np.array(['female'], dtype=object))
bad('pickled_poses.npz', poses=np.array([smplh], dtype=object))
bad('no_rate.npz', mocap_framerate=None)
bad('rates_disagree.npz', mocap_frame_rate=np.array(30))
bad('zero_rate.npz', mocap_framerate=np.array(0.0))
bad('frames.npz', trans=ztrans[:2])
bad('gender_value.npz', gender=np.array('robot'))
bad('betas_shape.npz', betas=np.zeros((2, 3, 4)))
bad('no_trans.npz', trans=None)
print('fixtures ok')
)PY";

}  // namespace ikeer::testing
