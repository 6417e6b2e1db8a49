"""Faults and hostile inputs: each ends in a clear error naming the problem, or a recovered identical result.

Read-only folders use real file modes (as root with the DAC-override capabilities dropped through
``setpriv``); a full disk is an ``ENOSPC`` from ``fsync`` where a checkpoint is written; kills are
``SIGKILL`` of the real CLI at a random point.
"""

from __future__ import annotations

import errno
import json
import os
import pickle
import random
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
import torch

from tests.conftest import TINY, compose_config, run_cli
from vint_adapt.atomic import FolderBusyError, WriteError, atomic_write, exclusive_writer, write_text
from vint_adapt.checkpoint import CheckpointError, save_checkpoint
from vint_adapt.config import validate
from vint_adapt.run_folder import RunFolderError, hold_run_dir
from vint_adapt.sim.collect import collect_dataset
from vint_adapt.train import _read_metrics, resume_path, run_training



def _default_mode() -> int:
    """The mode a plain ``open`` gives a new file under the current umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _train(workspace: Path, run_dir: Path, *overrides: str) -> dict:
    """A tiny from-scratch training in this process, configured exactly as the CLI would be."""
    cfg = compose_config(*TINY, "task=scratch", f"paths.cache_dir={workspace / '.cache'}", *overrides)
    validate(cfg)
    return run_training(cfg, run_dir)


def _files(root: Path) -> dict[str, bytes]:
    return {str(p.relative_to(root)): p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file()}


def _unprivileged(command: list[str]) -> list[str]:
    """``command`` run so that file modes apply (as root: without the DAC-override capabilities)."""
    if os.geteuid() != 0:
        return command
    if shutil.which("setpriv") is None:
        pytest.skip("running as root without setpriv: file modes cannot be made to apply")
    caps = "-dac_override,-dac_read_search"
    return ["setpriv", f"--bounding-set={caps}", f"--inh-caps={caps}", *command]


def _survivors(group: int) -> list[int]:
    """Live (non-zombie) processes of process group ``group``."""
    alive = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            fields = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[2]) == group and fields[0] != "Z":
            alive.append(int(entry.name))
    return alive


@pytest.fixture(scope="module")
def finished_run(workspace: Path) -> Path:
    run_dir = workspace / "faults_finished"
    _train(workspace, run_dir)
    return run_dir


# ------------------------------------------------------------------------------------------ atomic writes
def test_a_failed_write_keeps_the_old_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    path = write_text(tmp_path / "summary.json", "old")
    assert path.stat().st_mode & 0o777 == _default_mode()  # like any other output, not mkstemp's 0600
    with pytest.raises(WriteError, match=f"cannot write {path}: No space left on device"):
        with atomic_write(path) as handle:
            handle.write(b"new, half")
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
    assert path.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["summary.json"]
    model = save_checkpoint(tmp_path / "model.pt", {"w": torch.ones(2)})
    assert model.stat().st_mode & 0o777 == _default_mode()


def test_a_full_disk_while_checkpointing_fails_the_run(workspace: Path, tmp_path: Path, monkeypatch) -> None:
    real_fsync = os.fsync

    def disk_full_in_checkpoints(fd: int) -> None:
        if os.path.isfile(os.readlink(f"/proc/self/fd/{fd}")) and "checkpoints" in os.readlink(f"/proc/self/fd/{fd}"):
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", disk_full_in_checkpoints)
    run_dir = tmp_path / "full_disk"
    with pytest.raises(WriteError) as failure:
        _train(workspace, run_dir)
    assert f"cannot write {run_dir / 'checkpoints'}" in str(failure.value)
    assert "No space left on device" in str(failure.value)
    # nothing truncated under a final name, no temporary, and no output claims the run finished
    assert sorted(p.name for p in (run_dir / "checkpoints").iterdir()) == []
    assert not (run_dir / "model.pt").exists() and not (run_dir / "train_summary.json").exists()


def test_a_read_only_checkpoint_folder_fails_the_run(workspace: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "read_only_checkpoints"
    (run_dir / "checkpoints").mkdir(parents=True)
    (run_dir / "checkpoints").chmod(0o555)
    command = [sys.executable, "-m", "vint_adapt", *TINY, "task=scratch", f"paths.cache_dir={workspace / '.cache'}",
               f"hydra.run.dir={run_dir}"]
    proc = subprocess.run(_unprivileged(command), cwd=workspace, capture_output=True, text=True, timeout=300,
                          env={**os.environ, "PYTHONWARNINGS": "ignore"})
    assert proc.returncode != 0
    assert f"cannot write {run_dir / 'checkpoints'}" in proc.stderr and "Permission denied" in proc.stderr
    assert not (run_dir / "summary.json").exists() and not (run_dir / "model.pt").exists()


def test_a_read_only_run_folder_is_a_clear_error(workspace: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "read_only_run"
    run_dir.mkdir()
    run_dir.chmod(0o555)
    command = [sys.executable, "-m", "vint_adapt", "task=evaluate", "policy=straight", f"hydra.run.dir={run_dir}"]
    proc = subprocess.run(_unprivileged(command), cwd=workspace, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2
    assert f"cannot write the job log {run_dir}" in proc.stderr and "hydra.run.dir" in proc.stderr
    assert "Traceback" not in proc.stderr


# ---------------------------------------------------------------------------------------------- run folders
def test_a_rerun_into_a_finished_run_folder_is_refused_and_loses_nothing(workspace: Path, finished_run: Path) -> None:
    before = _files(finished_run)
    with pytest.raises(RunFolderError) as refused:
        _train(workspace, finished_run)
    message = str(refused.value)
    assert str(finished_run) in message and "model.pt" in message
    assert "task.resume=auto" in message and "hydra.run.dir=" in message and "task.overwrite=true" in message
    assert _files(finished_run) == before


def test_overwrite_replaces_the_whole_earlier_run(workspace: Path, finished_run: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "overwritten"
    shutil.copytree(finished_run, run_dir)
    write_text(run_dir / "eval" / "summary.json", "{}")  # an evaluation of the earlier run
    _train(workspace, run_dir, "task.overwrite=true", "seed=5")
    assert not (run_dir / "eval").exists()
    assert "seed: 5" in (run_dir / "resolved_config.yaml").read_text()
    assert json.loads((run_dir / "train_summary.json").read_text())["seed"] == 5


def test_skip_done_returns_a_finished_run_and_refuses_another(workspace: Path, tmp_path: Path) -> None:
    """A sweep re-run with task.skip_done=true skips the jobs it finished; a folder of other settings is refused."""
    run_dir = tmp_path / "straight"
    job = ["task=evaluate", "policy=straight", "eval.episodes=1", "eval.max_steps=4", "eval.pictures=false",
           f"hydra.run.dir={run_dir}"]
    run_cli(*job, cwd=workspace)
    before = _files(run_dir)
    again = run_cli(*job, "task.skip_done=true", "task.resume=auto", cwd=workspace)
    assert "already holds this run, finished" in again.stderr + again.stdout
    ours = lambda files: {k: v for k, v in files.items() if not k.startswith(".hydra") and not k.endswith(".log")}  # noqa: E731
    assert ours(_files(run_dir)) == ours(before)  # Hydra's own config copy and job log aside, nothing rewritten
    other = run_cli(*job, "task.skip_done=true", "eval.max_steps=5", cwd=workspace, check=False)
    assert other.returncode != 0 and "eval.max_steps (4 there, 5 now)" in other.stderr
    assert _files(run_dir)["summary.json"] == before["summary.json"]
    # a run made before a setting existed (its record lacks it) ran with that setting's default
    record = json.loads((run_dir / "record.json").read_text())
    del record["config.data.cross_drive"]
    write_text(run_dir / "record.json", json.dumps(record))
    older = run_cli(*job, "task.skip_done=true", cwd=workspace)
    assert "already holds this run, finished" in older.stderr + older.stdout
    newer = run_cli(*job, "task.skip_done=true", "data.cross_drive=0.5", cwd=workspace, check=False)
    assert newer.returncode != 0 and "data.cross_drive (0.0, its default, there, 0.5 now)" in newer.stderr


# ------------------------------------------------------------------------------------------------- resume
def test_a_second_job_on_a_held_run_folder_fails_at_once_and_touches_nothing(workspace: Path, finished_run: Path,
                                                                             tmp_path: Path) -> None:
    """Two resumes of one run once appended to the same metrics file; now the second job is refused at once."""
    before = _files(finished_run)
    with exclusive_writer(finished_run):  # as the first job holds it
        with pytest.raises(FolderBusyError, match=f"pid {os.getpid()}"):
            with hold_run_dir(finished_run):
                pass
        started = time.monotonic()
        proc = run_cli("task=scratch", *TINY, "task.resume=auto", f"paths.cache_dir={workspace / '.cache'}",
                       f"hydra.run.dir={finished_run}", cwd=workspace, check=False)
        assert proc.returncode != 0 and f"being written by another process (pid {os.getpid()})" in proc.stderr
        assert time.monotonic() - started < 120  # refused before any work, not after a wait
    assert {k: v for k, v in _files(finished_run).items() if not k.startswith((".hydra", "__main__"))} == \
        {k: v for k, v in before.items() if not k.startswith((".hydra", "__main__"))}
    with hold_run_dir(finished_run):  # released with its holder
        pass


def test_a_metrics_file_written_by_two_processes_is_read_without_its_bad_rows_and_kept(tmp_path: Path) -> None:
    path = tmp_path / "metrics.csv"
    path.write_text("epoch,step,train/total_loss_step\n0,9,0.5\n,19,,0.3,0.2\n0,29,0.4\n")
    rows = _read_metrics(path)
    assert [row["step"] for row in rows] == ["9", "29"]
    assert (tmp_path / "metrics.csv.malformed").read_text() == path.read_text()


def test_a_damaged_last_checkpoint_is_refused_naming_it_and_a_good_one(workspace: Path, finished_run: Path,
                                                                         tmp_path: Path) -> None:
    run_dir = tmp_path / "damaged"
    shutil.copytree(finished_run, run_dir)
    last = run_dir / "checkpoints" / "last.ckpt"
    data = last.read_bytes()
    last.write_bytes(data[: len(data) // 2])  # a copy cut short, a disk fault
    with pytest.raises(CheckpointError) as refused:
        _train(workspace, run_dir, "task.resume=auto")
    message = str(refused.value)
    assert f"cannot resume from {last}" in message and "damaged or truncated" in message
    assert "no other checkpoint in its folder can resume" in message  # best-*.ckpt holds weights only
    good = run_dir / "checkpoints" / "copy-of-last.ckpt"
    good.write_bytes(data)
    cfg = compose_config(*TINY, "task=scratch", "task.resume=auto", f"paths.cache_dir={workspace / '.cache'}")
    with pytest.raises(CheckpointError, match=f"a good checkpoint beside it: task.resume={good}"):
        resume_path(cfg, run_dir)


class _Payload:
    """Pickles as a call that would write ``marker`` when unpickled by a full (unsafe) load."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (exec, (f"open({str(self.marker)!r}, 'w').write('ran')",))


def test_a_malicious_resume_file_is_refused_and_never_runs(workspace: Path, tmp_path: Path) -> None:
    marker, evil = tmp_path / "ran.txt", tmp_path / "evil.ckpt"
    torch.save({"state_dict": {}, "loops": _Payload(marker)}, evil)
    cfg = compose_config(*TINY, "task=scratch", f"task.resume={evil}", f"paths.cache_dir={workspace / '.cache'}")
    with pytest.raises(CheckpointError, match="weights-only load refuses") as refused:
        resume_path(cfg, tmp_path)
    assert str(evil) in str(refused.value) and not marker.exists()
    with open(tmp_path / "plain.pkl", "wb") as handle:  # not even a torch archive
        pickle.dump(_Payload(marker), handle)
    cfg.task.resume = str(tmp_path / "plain.pkl")
    with pytest.raises(CheckpointError, match="plain.pkl"):
        resume_path(cfg, tmp_path)
    assert not marker.exists()


# ------------------------------------------------------------------------------------------ configuration
@pytest.mark.parametrize("overrides, key", [
    (["task=collect", "data.hours=-1"], "data.hours must be > 0, got -1"),
    (["data.pool_hours=0"], "data.pool_hours must be > 0"),
    (["data.batch_size=0"], "data.batch_size must be >= 1"),
    (["eval.episodes=0"], "eval.episodes must be >= 1"),
    (["trainer.max_steps=0"], "trainer.max_steps must be -1 (no limit) or >= 1"),
    (["optim.lr=-1e-4"], "optim.lr must be >= 0"),
    (["data.fraction=1.5"], "data.fraction must be in (0, 1]"),
    (["+data.hourz=1"], "unknown config key(s): data.hourz"),
    (["+trainer.max_stepz=3"], "unknown config key(s): trainer.max_stepz"),
    (["+lr=1"], "unknown config key(s): lr"),
])
def test_bad_values_and_unknown_keys_are_named(overrides: list[str], key: str, tmp_path: Path) -> None:
    with pytest.raises(ValueError) as refused:
        validate(compose_config(*overrides, f"paths.cache_dir={tmp_path}"))
    assert key in str(refused.value)


def test_known_trainer_arguments_and_an_unwritable_cache_are_judged_right(tmp_path: Path) -> None:
    validate(compose_config("+trainer.accumulate_grad_batches=2", f"paths.cache_dir={tmp_path}"))
    blocked = tmp_path / "a_file"
    blocked.write_text("")
    with pytest.raises(ValueError, match=f"paths.cache_dir={blocked / 'cache'} cannot be written"):
        validate(compose_config(f"paths.cache_dir={blocked / 'cache'}"))


def test_an_unknown_plus_key_fails_before_any_work(workspace: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "typo"
    proc = run_cli(*TINY, "task=scratch", "+trainer.gradient_clip_vall=1", f"paths.cache_dir={workspace / '.cache'}",
                   f"hydra.run.dir={run_dir}", cwd=workspace, check=False)
    assert proc.returncode != 0 and "trainer.gradient_clip_vall" in proc.stderr
    assert not (run_dir / "resolved_config.yaml").exists()


# ---------------------------------------------------------------------------------------- kills and workers
def test_killed_collection_leaves_no_orphan_and_its_rerun_is_identical(tmp_path: Path) -> None:
    hours = 0.05  # 3 trajectories: the first round runs in 2 worker processes
    reference = collect_dataset("target", tmp_path / "reference", hours=hours, seed=0, progress=False, workers=1)
    out = tmp_path / "killed"
    command = [sys.executable, "-m", "vint_adapt", "task=collect", "env=target", f"data.root={out}", f"data.hours={hours}"]
    proc = subprocess.Popen([*command, f"hydra.run.dir={tmp_path / 'run1'}"], cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.time() + 120
    while len(_survivors(proc.pid)) < 3 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.05)  # until both workers drive
    time.sleep(random.Random(21).uniform(0.1, 1.5))  # then a random point of their first trajectories
    assert proc.poll() is None and len(_survivors(proc.pid)) == 3, "the workers were not caught running"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(1.0)
    assert _survivors(proc.pid) == [], "collection workers outlived their killed parent"
    subprocess.run([*command, f"hydra.run.dir={tmp_path / 'run2'}"], cwd=tmp_path, check=True, capture_output=True,
                   timeout=300)
    assert _files(out) == _files(reference)


def test_a_second_writer_of_a_dataset_waits_and_a_dead_holder_frees_it(tmp_path: Path) -> None:
    root = tmp_path / "data"
    with exclusive_writer(root):
        with pytest.raises(FolderBusyError, match=f"being written by another process \\(pid {os.getpid()}\\)"):
            collect_dataset("target", root, hours=0.005, seed=0, progress=False, lock_timeout=0.3)
    holder = subprocess.Popen([sys.executable, "-c", "import sys, time; from vint_adapt.atomic import exclusive_writer\n"
                               f"with exclusive_writer({str(root)!r}):\n print('held', flush=True); time.sleep(600)"],
                              stdout=subprocess.PIPE, text=True)
    assert holder.stdout.readline().strip() == "held"
    with pytest.raises(FolderBusyError):
        with exclusive_writer(root, timeout=0.2):
            pass
    holder.kill()
    holder.wait()
    with exclusive_writer(root, timeout=2.0):  # the kernel released the dead holder's lock
        pass


def test_killed_training_leaves_no_data_worker_behind_and_resumes(workspace: Path, tmp_path: Path) -> None:
    run_dir = tmp_path / "killed_training"
    tiny = [o for o in TINY if not o.startswith(("trainer.max_epochs", "trainer.limit_train_batches"))]
    command = [sys.executable, "-m", "vint_adapt", *tiny, "task=scratch", "data.num_workers=1", "trainer.max_epochs=6",
               "trainer.limit_train_batches=3", f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={run_dir}"]
    log = tmp_path / "killed_training.log"  # what the run did, named in the message if no worker shows up
    with log.open("w") as sink:
        proc = subprocess.Popen(command, cwd=workspace, start_new_session=True, stdout=sink, stderr=subprocess.STDOUT,
                                env={**os.environ, "PYTHONWARNINGS": "ignore"})
    deadline = time.time() + 300
    while len(_survivors(proc.pid)) < 2 and proc.poll() is None and time.time() < deadline:
        time.sleep(0.1)  # until its data-loading worker runs
    seen = proc.poll() is None and len(_survivors(proc.pid)) >= 2
    if not seen:
        proc.kill()
    assert seen, f"no data worker was seen (exit code {proc.poll()}); the run's log ends:\n{log.read_text()[-3000:]}"
    time.sleep(random.Random(7).uniform(0.2, 2.0))
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    time.sleep(1.0)
    assert _survivors(proc.pid) == [], "a data-loading worker outlived its killed parent"
    # killed before or after its first checkpoint, the same command with task.resume=auto finishes the run
    subprocess.run([*command, "task.resume=auto"], cwd=workspace, check=True, capture_output=True, timeout=600)
    assert json.loads((run_dir / "train_summary.json").read_text())["global_steps"] == 18
