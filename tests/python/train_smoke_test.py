"""The trainer's smoke test: a tiny audio -> motion model trained on a real run's shards.

A 1-D convolution from log-mel windows to `motion` windows (normalised with the corpus
statistics) is trained for a few hundred Adam steps on the train split of the fixture
(configs/demo.yaml on a short demo corpus, see make_fixture.py) through ShardDataset and a
torch DataLoader with 2 workers. Checked:
  - the loss curve (printed) falls below 50 % of the first step's, and below the loss of
    predicting the corpus mean (1.0 in normalised units: the model learned from the data);
  - the model uses the audio: the same windows with their mel frames taken from other windows
    of the batch give a clearly higher loss (mel and motion are aligned in what it learned);
  - its output goes back to a robot trajectory the project's checks accept: the shards' joint
    order is the project robot's (robot.yaml), rotations rebuilt from r6 are proper, and the
    angles clipped to the URDF limits pass robot_attributes' joint-limit and joint-velocity
    checks (before clipping the fraction of frames out of limits is printed).

    train_smoke_test.py FIXTURE_DIR
"""

import os
import sys
import time

import numpy as np

SRC = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..")
sys.path.insert(0, os.path.join(SRC, "python"))

import torch  # noqa: E402
from torch import nn  # noqa: E402

import ikeer_data  # noqa: E402
from ikeer_data import RobotLimits, ShardDataset, corpus_stats, normalize, denormalize  # noqa

STEPS, BATCH, LR = 300, 16, 3e-3


class MelToMotion(nn.Module):
    """(B, T, 80) log-mel -> (B, T, 38) normalised motion; same length, 'same' padding."""

    def __init__(self, mels=80, motion=38, hidden=64):
        super().__init__()
        self.net = nn.Sequential(
            nn.Conv1d(mels, hidden, 5, padding=2), nn.GELU(),
            nn.Conv1d(hidden, hidden, 5, padding=4, dilation=2), nn.GELU(),
            nn.Conv1d(hidden, motion, 5, padding=2))

    def forward(self, mel):
        return self.net(mel.transpose(1, 2)).transpose(1, 2)


def batches_forever(ds, loader):
    epoch = 0
    while True:
        ds.set_epoch(epoch)
        for b in loader:
            yield b
        epoch += 1


def main():
    run = os.path.join(sys.argv[1], "run")
    torch.manual_seed(0)
    torch.set_num_threads(1)
    t0 = time.time()
    stats = corpus_stats(run, "train", ("motion", "mel"))
    ds = ShardDataset(run, "train", window_s=2.0, hop_s=0.1, fields=("motion", "mel"),
                      shuffle=True, seed=0, shuffle_buffer=256)
    print(f"train: {len(ds.index.shards)} shards, {ds.index.nsamples} samples, "
          f"{ds.num_windows()} windows of 2 s; motion std over channels "
          f"{stats['motion']['std'].min():.3g}..{stats['motion']['std'].max():.3g}")
    loader = torch.utils.data.DataLoader(ds, batch_size=BATCH, num_workers=2, drop_last=True)
    model = MelToMotion()
    opt = torch.optim.Adam(model.parameters(), lr=LR)
    losses = []
    for step, b in zip(range(STEPS), batches_forever(ds, loader)):
        mel = normalize(b["mel"], stats["mel"])
        target = normalize(b["motion"], stats["motion"])
        loss = nn.functional.mse_loss(model(mel), target)
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(loss.item())
        if step % 20 == 0 or step == STEPS - 1:
            print(f"step {step:4d}  loss {loss.item():.4f}", flush=True)
    first, last = losses[0], float(np.mean(losses[-20:]))
    print(f"loss: first step {first:.4f}, mean of the last 20 steps {last:.4f} "
          f"({100 * last / first:.1f} % of the first); predicting the mean = 1.0")
    assert last < 0.5 * first, (first, last)
    assert last < 1.0, last

    # The model uses the audio: aligned vs. mel from other windows of the same batch.
    model.eval()
    eval_ds = ShardDataset(run, "train", 2.0, 2.0, fields=("motion", "mel"), shuffle=False)
    aligned, swapped, n = 0.0, 0.0, 0
    outputs = []
    gen = torch.Generator().manual_seed(0)
    with torch.no_grad():
        for b in torch.utils.data.DataLoader(eval_ds, batch_size=64):
            mel = normalize(b["mel"], stats["mel"])
            target = normalize(b["motion"], stats["motion"])
            pred = model(mel)
            perm = torch.randperm(len(mel), generator=gen)
            aligned += nn.functional.mse_loss(pred, target, reduction="sum").item()
            swapped += nn.functional.mse_loss(model(mel[perm]), target, reduction="sum").item()
            n += target.numel()
            outputs.append((b, denormalize(pred, stats["motion"]).numpy()))
    aligned, swapped = aligned / n, swapped / n
    print(f"held-in loss with its own mel {aligned:.4f}, with another window's mel "
          f"{swapped:.4f}")
    assert swapped > 1.2 * aligned, (aligned, swapped)

    # Back to the robot: joint order from the shard metadata, the project's URDF limits.
    robot = RobotLimits.from_robot_yaml(
        os.path.join(SRC, "configs", "robots", "unitree_g1_29dof", "robot.yaml"))
    first_shard = ds.index.shards[0]
    meta = next(ikeer_data.iter_samples(first_shard.path, fields=["json"]))["json"]
    robot.check_joint_order(meta["joint_names"])
    fps = float(meta["fps"])
    frames, out_of_limits, worst = 0, 0, 0.0
    rmse_model, rmse_mean = [], []
    for b, pred in outputs:
        for i in range(len(pred)):
            traj = ikeer_data.motion_to_trajectory(pred[i])
            R = traj["R_WR"]
            assert np.allclose(R.transpose(0, 2, 1) @ R, np.eye(3), atol=1e-9)
            assert np.allclose(np.linalg.det(R), 1.0, atol=1e-9)
            raw = robot.check(traj["dof"], fps)
            frames += raw["frames"]
            out_of_limits += raw["limit_violation_frames"]
            worst = max(worst, raw["max_limit_excess_rad"])
            clipped = robot.clip(traj["dof"])
            report = robot.check(clipped, fps)
            assert report["ok"], report
            truth = b["motion"][i].numpy()[:, 6:35].astype(np.float64)
            rmse_model.append(np.sqrt(np.mean((clipped - truth) ** 2)))
            rmse_mean.append(np.sqrt(np.mean((stats["motion"]["mean"][6:35] - truth) ** 2)))
    print(f"reconstruction: {len(rmse_model)} windows, {frames} frames; out of URDF limits "
          f"before clipping {out_of_limits} frames (worst {worst:.3f} rad), after clipping 0; "
          f"joint-velocity limits held; joint RMSE model {np.mean(rmse_model):.4f} rad vs "
          f"corpus mean {np.mean(rmse_mean):.4f} rad")
    assert np.mean(rmse_model) < np.mean(rmse_mean)
    print(f"OK in {time.time() - t0:.1f} s")


if __name__ == "__main__":
    main()
