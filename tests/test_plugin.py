"""A goal modality from an external package (tests/data/heading_plugin), found through entry points only.

The plugin is pip-installed (``--target``, no index, no build isolation) into a temporary directory that goes
on ``PYTHONPATH`` of subprocesses only, so this test environment and the core stay untouched. It is the
docs/adapters.md example, verbatim.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import REPO, TINY
from vint_adapt.registry import ADAPTER_GROUP, TASK_GROUP

PLUGIN = REPO / "tests" / "data" / "heading_plugin"
CORE = ("vint_adapt", "adapters", "tasks", "conf")

# Run in the plugin environment: the run's model.pt rebuilds with the plugin's adapter, and the plugin's
# heading labels agree with its closed-loop goals, also with waypoint_spacing > 1.
CHECK_SCRIPT = r"""
import json, sys
import numpy as np, torch
from vint_adapt.data import SamplingConfig, ViNTDataset
from vint_adapt.data.sampling import sample_rng
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import available_adapters, available_tasks, get_task
from vint_adapt.tasks import GoalContext
from vint_adapt.training.build import load_model

model = load_model(sys.argv[1])
enc = model.goal_encoder
out = {"adapters": available_adapters(), "tasks": available_tasks(),
       "encoder": f"{type(enc).__module__}.{type(enc).__qualname__}", "feature_dim": enc.feature_dim}
with torch.no_grad():
    dist, actions = model(torch.randn(2, 6, 64, 85), torch.tensor([0.3, -0.3]))
    token = model.encode_goal(torch.randn(2, 6, 64, 85), torch.tensor([0.3, -0.3]))
out["shapes"] = [list(dist.shape), list(actions.shape), list(token.shape)]
out["goal_matters"] = bool((token[0] - token[1]).abs().max() > 0)

heading = 0.4 + 0.05 * np.arange(40)  # a left turn, 4 Hz, 0.25 m per frame
steps = 0.25 * np.stack([np.cos(heading), np.sin(heading)], axis=1)
traj = Trajectory("arc", np.zeros((40, 4, 5, 3), np.uint8), np.vstack([[0, 0], np.cumsum(steps[:-1], 0)]),
                  heading, metric_waypoint_spacing=0.25, fps=4.0)
task = get_task("heading")()
dataset = ViNTDataset([traj], task, SamplingConfig(context_size=1, len_traj_pred=3, waypoint_spacing=2), seed=5)
errors = []
for index in range(len(dataset)):
    sample = dataset.samples[index]
    draw = task.draw_goal(sample_rng(5, 0, index), sample, [traj], dataset.goals_index, dataset.config)
    ctx = GoalContext(traj.position[sample.curr_time], float(traj.yaw[sample.curr_time]),
                      traj.position[draw.goal_time], float(traj.yaw[draw.goal_time]), normalizer=0.5)
    errors.append(abs(float(dataset[index]["goal"]) - float(task.eval_goal(ctx))))
out["label_samples"], out["label_max_error"] = len(errors), max(errors)
print("RESULT " + json.dumps(out))
"""


def _readme_section() -> str:
    text = (REPO / "docs" / "adapters.md").read_text()
    match = re.search(r"^# Adding a goal modality\n(.*)", text, flags=re.S | re.M)
    assert match, "docs/adapters.md has no 'Adding a goal modality' title"
    return match.group(1)


def _code_block(section: str, lang: str) -> str:
    blocks = re.findall(rf"^```{lang}\n(.*?)^```", section, flags=re.S | re.M)
    assert len(blocks) == 1, f"expected one ```{lang} block in docs/adapters.md, found {len(blocks)}"
    return blocks[0]


def test_readme_example_is_the_plugin_package() -> None:
    section = _readme_section()
    plugin_py = _code_block(section, "python")
    pyproject = _code_block(section, "toml")
    assert plugin_py == (PLUGIN / "my_heading" / "plugin.py").read_text()
    assert pyproject == (PLUGIN / "pyproject.toml").read_text()
    assert "python -m vint_adapt task=gps_adapt adapter.name=heading task.goal=heading" in section
    try:
        import tomllib  # Python >= 3.11
    except ImportError:  # pragma: no cover
        tomllib = pytest.importorskip("tomli")
    assert tomllib.loads(pyproject)["project"]["entry-points"] == {
        ADAPTER_GROUP: {"heading": "my_heading.plugin:build_adapter"},
        TASK_GROUP: {"heading": "my_heading.plugin:HeadingTask"},
    }


def test_core_does_not_know_the_plugin() -> None:
    for top in CORE:
        for path in (REPO / top).rglob("*"):
            if path.suffix in (".py", ".yaml", ".toml"):
                text = path.read_text()
                assert "my_heading" not in text and "HeadingAdapter" not in text, path


@pytest.fixture(scope="module")
def plugin_env(tmp_path_factory) -> dict[str, str]:
    """Environment variables of a Python that has the plugin installed (in a temporary --target dir)."""
    root = tmp_path_factory.mktemp("heading_plugin")
    src, site = root / "src", root / "site"
    # a copy: the build writes build/ and *.egg-info next to the sources
    shutil.copytree(PLUGIN, src, ignore=shutil.ignore_patterns("build", "*.egg-info", "__pycache__"))
    proc = subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation", "--no-index",
         "--target", str(site), str(src)],
        capture_output=True, text=True, timeout=300,
    )
    assert proc.returncode == 0, f"pip install of the plugin failed:\n{proc.stdout}\n{proc.stderr}"
    entry_points = next(site.glob("my_heading-*.dist-info")) / "entry_points.txt"
    assert f"[{ADAPTER_GROUP}]" in entry_points.read_text() and f"[{TASK_GROUP}]" in entry_points.read_text()
    path = os.pathsep.join(p for p in (str(site), os.environ.get("PYTHONPATH")) if p)
    # OMP_NUM_THREADS=1: the tiny model is overhead-bound; 2 OpenMP threads on a busy 2-core box spin
    return {**os.environ, "PYTHONPATH": path, "PYTHONWARNINGS": "ignore", "OMP_NUM_THREADS": "1"}


def _run(args: list[str], cwd: Path, env: dict[str, str]) -> subprocess.CompletedProcess:
    proc = subprocess.run([sys.executable, *args], cwd=cwd, env=env, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"{' '.join(args[:3])} failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-5000:]}"
    return proc


def test_plugin_trains_through_hydra_and_rebuilds(
    plugin_env: dict[str, str], workspace: Path, tiny_backbone: Path, tmp_path: Path
) -> None:
    run_dir = tmp_path / "heading_run"
    _run(["-m", "vint_adapt", "task=gps_adapt", "adapter.name=heading", "task.goal=heading", *TINY,
          f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
          f"hydra.run.dir={run_dir}"], cwd=workspace, env=plugin_env)
    summary = json.loads((run_dir / "train_summary.json").read_text())
    assert summary["adapter"] == "heading" and summary["goal"] == "heading" and summary["task"] == "gps_adapt"
    assert summary["global_steps"] == 2
    assert all(v == v for k, v in summary["metrics"].items() if "loss" in k)  # finite losses logged

    proc = _run(["-c", CHECK_SCRIPT, str(run_dir / "model.pt")], cwd=tmp_path, env=plugin_env)
    result = json.loads(proc.stdout.split("RESULT ", 1)[1])
    assert result["encoder"] == "my_heading.plugin.HeadingAdapter" and result["feature_dim"] == 512
    assert {"heading", "gps", "command", "image"} <= set(result["adapters"])
    assert {"heading", "position", "routing", "image"} <= set(result["tasks"])
    assert result["shapes"] == [[2, 1], [2, 3, 4], [2, 1, 512]] and result["goal_matters"]
    assert result["label_samples"] > 5 and result["label_max_error"] < 1e-6


def test_plugin_adapter_is_covered_by_the_contract_test(plugin_env: dict[str, str]) -> None:
    """The contract test parametrises over every registered adapter: the plugin's is checked with no edit."""
    proc = _run(["-m", "pytest", "tests/test_adapter_contract.py", "-q", "-k", "heading"], cwd=REPO, env=plugin_env)
    counts = re.search(r"(\d+) passed", proc.stdout)
    # as many contract tests as a built-in adapter gets
    builtin = _run(["-m", "pytest", "tests/test_adapter_contract.py", "-q", "--collect-only", "-k", "gps"],
                   cwd=REPO, env=plugin_env)
    expected = len([line for line in builtin.stdout.splitlines() if "::" in line])
    assert expected >= 6 and counts and int(counts.group(1)) == expected and "failed" not in proc.stdout, (
        expected, proc.stdout[-2000:])
