"""`NewestBufferCheckpoint`: SB3's CheckpointCallback that keeps one replay buffer, the newest;
`checkpoint_files`: the names of a checkpoint's files."""

from __future__ import annotations

from pathlib import Path

from stable_baselines3.common.callbacks import CheckpointCallback

PREFIX = "rl_model"
"""``name_prefix`` of a run's checkpoints."""


def checkpoint_files(folder: Path, steps: int, prefix: str = PREFIX) -> tuple[Path, Path, Path]:
    """(model .zip, VecNormalize .pkl, replay buffer .pkl) of the checkpoint at ``steps`` in
    ``folder``, named as SB3's CheckpointCallback names them for ``name_prefix=prefix``; the
    files may not exist (only SAC saves a buffer, and only the newest checkpoint keeps one)."""
    return (folder / f"{prefix}_{steps}_steps.zip",
            folder / f"{prefix}_vecnormalize_{steps}_steps.pkl",
            folder / f"{prefix}_replay_buffer_{steps}_steps.pkl")


class NewestBufferCheckpoint(CheckpointCallback):
    """A CheckpointCallback that, with ``save_replay_buffer``, deletes the replay buffer of every
    earlier checkpoint once it has saved a new one; models and VecNormalize statistics are kept
    for every checkpoint, as SB3 keeps them.

    A SAC buffer of a million transitions (`sac.yml`'s) pickles to 72 MB whatever its fill, so a
    checkpoint every 100k steps of a 1.9M-step run kept 1.4 GB of buffers, of which ``--resume``
    reads one.
    """

    def _on_step(self) -> bool:
        saving = self.n_calls % self.save_freq == 0
        result = super()._on_step()
        if saving and self.save_replay_buffer:
            newest = Path(self._checkpoint_path("replay_buffer_", extension="pkl"))
            for older in newest.parent.glob(f"{self.name_prefix}_replay_buffer_*_steps.pkl"):
                if older != newest:
                    older.unlink()
        return result
