"""One run per run folder: a second run never writes over, or beside, the outputs of an earlier one."""

from __future__ import annotations

import contextlib
import logging
import os
import shutil
from pathlib import Path
from typing import Iterator

log = logging.getLogger(__name__)

# what a training or evaluation job writes into its folder (Hydra's own .hydra/ and job log are not ours)
RUN_OUTPUTS = ("resolved_config.yaml", "checkpoints", "csv", "model.pt", "trained_parts.pt", "lora_adapter",
               "train_summary.json", "summary.json", "eval", "wandb", "graph.json", "nodes", "localization.json")
LAST_CHECKPOINT = Path("checkpoints") / "last.ckpt"


class RunFolderError(RuntimeError):
    """The run folder already holds a run and the configuration does not say what to do with it."""


def existing_outputs(run_dir: str | Path) -> list[str]:
    """The names in :data:`RUN_OUTPUTS` that ``run_dir`` already holds (an empty folder holds nothing)."""
    run_dir = Path(run_dir)
    return [name for name in RUN_OUTPUTS
            if (run_dir / name).is_file() or ((run_dir / name).is_dir() and any((run_dir / name).iterdir()))]


def claim_run_dir(run_dir: str | Path, resume: str | None = None, overwrite: bool = False) -> None:
    """Make ``run_dir`` safe to write a run into, or refuse with the ways out.

    - empty (of our outputs): nothing to do;
    - ``overwrite``: the earlier run's outputs are deleted first, so the folder never mixes two runs;
    - ``resume`` set and the folder's run has a checkpoint to continue: it is continued (Lightning restores it);
    - ``resume=auto`` with no checkpoint: an unfinished run (no ``model.pt``) is cleared and starts again, a
      finished one is refused (its checkpoints are gone; continuing would silently replace its results);
    - otherwise a :class:`RunFolderError` names the folder, what it holds and the three ways out.
    """
    run_dir = Path(run_dir)
    found = existing_outputs(run_dir)
    if not found:
        return
    if overwrite:
        log.warning("task.overwrite=true: deleting the earlier run's %s in %s", ", ".join(found), run_dir)
        _remove(run_dir, found)
        return
    if resume and resume != "auto":
        return  # an explicit checkpoint file: its fit continues here (its validity is checked before use)
    if resume == "auto":
        if (run_dir / LAST_CHECKPOINT).is_file():
            return
        if "model.pt" not in found:
            log.warning("task.resume=auto: %s holds an unfinished run with no checkpoint yet (%s); starting it again",
                        run_dir, ", ".join(found))
            _remove(run_dir, found)
            return
    raise RunFolderError(
        f"{run_dir} already holds a run ({', '.join(found)}) and would be overwritten. Either continue it with "
        f"task.resume=auto (needs its {LAST_CHECKPOINT}), write the new run elsewhere with hydra.run.dir=<new folder>, "
        f"or replace it with task.overwrite=true (deletes the earlier run's outputs)")


# where a launcher (Lightning DDP, torchrun, SLURM) puts a process's rank; absent = a single process, rank 0
_RANK_VARIABLES = ("RANK", "LOCAL_RANK", "SLURM_PROCID")


def is_rank_zero() -> bool:
    """Whether this process is rank 0 of its job (the one that owns the run folder), read from the launcher's
    environment as Lightning does, without importing it."""
    return all(int(os.environ.get(name, 0) or 0) == 0 for name in _RANK_VARIABLES)


@contextlib.contextmanager
def hold_run_dir(run_dir: str | Path) -> Iterator[None]:
    """Hold ``run_dir`` for one job: a second job on the same folder (a second resume of a run still going, a
    duplicated command) fails at once with :class:`~vint_adapt.atomic.FolderBusyError` naming the holder's pid,
    instead of both appending to one metrics file and racing on its checkpoints. Rank 0 holds it; the other
    ranks of a DDP job work in the folder rank 0 holds. The kernel frees the lock when the holder dies."""
    from vint_adapt.atomic import exclusive_writer

    if not is_rank_zero():
        yield
        return
    with exclusive_writer(run_dir, timeout=0):
        yield


def _remove(run_dir: Path, names: list[str]) -> None:
    for name in names:
        path = run_dir / name
        if path.is_dir() and not path.is_symlink():
            shutil.rmtree(path)
        else:
            path.unlink()
