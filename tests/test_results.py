"""Sweeps through the real Hydra launchers, collected into the results table and the analysis notebook."""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.conftest import TINY, run_cli
from vint_adapt.results import (
    COLUMNS,
    DATA_OPTIONS,
    EVAL_METRICS,
    PAPER_COLUMNS,
    JobSkippedWarning,
    collect_rows,
    execute_notebook,
    method_family,
    method_label,
    paper_table,
    read_csv,
    write_csv,
)

TASKS = ("gps_adapt", "scratch")
HOURS = (0.005, 0.01)  # within the train split of TINY's data.pool_hours=0.02
EVAL = ["task.evaluate_after=true", "eval.episodes=1", "eval.max_steps=10", "eval.route_length=40",
        "eval.pictures=false"]
TINY_NO_EVAL_FLAG = [o for o in TINY if not o.startswith("task.evaluate_after")]


def _common(workspace: Path, tiny_backbone: Path) -> list[str]:
    return [f"backbone.checkpoint={tiny_backbone}", f"paths.cache_dir={workspace / '.cache'}",
            "+trainer.num_sanity_val_steps=0"]


@pytest.fixture(scope="module")
def sweep(workspace: Path, tiny_backbone: Path, tmp_path_factory) -> Path:
    """A 2 recipes x 2 data sizes sweep, trained and evaluated, through the basic launcher."""
    sweep_dir = tmp_path_factory.mktemp("results") / "sweep"
    run_cli("-m", f"task={','.join(TASKS)}", f"data.hours={','.join(map(str, HOURS))}", *TINY_NO_EVAL_FLAG, *EVAL,
            *_common(workspace, tiny_backbone), f"hydra.sweep.dir={sweep_dir}", cwd=workspace)
    return sweep_dir


def test_basic_sweep_collects_into_one_row_per_job(sweep: Path, tmp_path: Path, tiny_backbone: Path) -> None:
    crashed = tmp_path / "crashed_job"
    (crashed / ".hydra").mkdir(parents=True)  # a job that died before writing summary.json
    (crashed / ".hydra" / "config.yaml").write_text("task: {name: gps_adapt}\n")
    out = tmp_path / "table.csv"
    proc = subprocess.run([sys.executable, "-m", "vint_adapt.results", str(sweep), str(crashed), "--out", str(out)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert str(crashed) in proc.stderr and "no summary.json" in proc.stderr
    assert "4 jobs (4 evaluated)" in proc.stdout and "Images success" in proc.stdout

    rows = read_csv(out)
    assert len(rows) == 4 and list(rows[0]) == list(COLUMNS)
    assert sorted((r["task"], r["data_hours"]) for r in rows) == sorted((t, h) for t in TASKS for h in HOURS)
    for row in rows:
        summary = json.loads((Path(row["job_dir"]) / "summary.json").read_text())
        assert Path(row["job_dir"]).parent == sweep.resolve()
        assert row["train_hours"] == pytest.approx(summary["train_hours"]) and 0 < row["train_hours"] <= 0.02
        assert row["kind"] == "train" and row["seed"] == 0 and row["global_steps"] == 2
        assert row["eval_town"] == "val" and row["episodes"] == 1  # the default: settings are chosen on val
        for key in EVAL_METRICS:  # a road piece one short episode never drove has an empty cell
            value = summary["evaluation"][key]
            assert row[key] == pytest.approx(value) if not math.isnan(value) else row[key] is None, key
            if not any(unit in key for unit in ("offset", "speed")) and row[key] is not None:  # fractions
                assert 0.0 <= row[key] <= 1.0, key  # (offsets are signed metres, speeds m/s)
        assert row["trainable_params"] == summary["trainable_params"] <= row["total_params"]
        assert row["train_seconds"] > 0
    labels = {r["task"]: (r["method"], r["family"], r["goal"], r["adapter"], r["init"]) for r in rows}
    assert labels["gps_adapt"] == ("ViNT (pretrained) + GPS adapter", "ViNT", "position", "gps", "pretrained")
    assert labels["scratch"] == ("Scratch (image goals)", "Scratch", "image", "image", "scratch")
    # each label is what the run's recipe declared, in the run's own record; a run without one (made before
    # records existed) is read the old way, with the same family
    for row in rows:
        record = json.loads((Path(row["job_dir"]) / "record.json").read_text())
        assert record["config.task.label"] == row["method"] and record["config.task.family"] == row["family"]
        assert record["eval.success"] == pytest.approx(row["success"]) and record["run.kind"] == "train"
    legacy = tmp_path / "legacy_job"
    shutil.copytree(Path(rows[0]["job_dir"]), legacy, ignore=shutil.ignore_patterns("record.json", "checkpoints"))
    (legacy_row,) = collect_rows([legacy])
    assert legacy_row["family"] == rows[0]["family"] and legacy_row["success"] == pytest.approx(rows[0]["success"])
    assert {key: legacy_row[key] for key in DATA_OPTIONS} == dict.fromkeys(DATA_OPTIONS, 0.0)  # their defaults
    assert {r["task"]: r["lr"] for r in rows} == {"gps_adapt": 1e-4, "scratch": 5e-4}  # the recipes' lrs
    assert all(r["adapter_lr"] is None and r["colour_jitter"] == 0.0 for r in rows)
    backbones = {r["task"]: r["backbone"] for r in rows}  # which pretrained checkpoint a row adapted
    assert backbones["gps_adapt"] == str(tiny_backbone) and backbones["scratch"] is None
    (pretraining,) = collect_rows([tiny_backbone.parent])  # a pretraining row's backbone is the one it made
    assert pretraining["family"] == "Pretraining" and pretraining["backbone"] == str(tiny_backbone.resolve())
    # the in-process API agrees with the CLI's file, and warns about the same folder
    with pytest.warns(JobSkippedWarning, match="crashed_job"):
        direct = collect_rows([sweep, crashed])
    assert read_csv(write_csv(direct, tmp_path / "again.csv")) == rows


def test_joblib_sweep_runs_parallel_jobs_without_evaluation(
    sweep: Path, workspace: Path, tiny_backbone: Path, tmp_path: Path
) -> None:
    # depends on `sweep`: the shared target-town dataset is collected before the jobs run in parallel
    sweep_dir = tmp_path / "joblib_sweep"
    proc = run_cli("-m", "hydra/launcher=joblib", "hydra.launcher.n_jobs=2", "task=gps_adapt,command_adapt",
                   "data.hours=0.01", *TINY, *_common(workspace, tiny_backbone), f"hydra.sweep.dir={sweep_dir}",
                   cwd=workspace)
    assert "Joblib.Parallel(n_jobs=2" in proc.stdout + proc.stderr
    rows = read_csv(write_csv(collect_rows([sweep_dir]), tmp_path / "table.csv"))
    assert sorted(r["task"] for r in rows) == ["command_adapt", "gps_adapt"]
    assert sorted(Path(r["job_dir"]).name for r in rows) == ["0", "1"]
    assert {r["method"] for r in rows} == {"ViNT (pretrained) + GPS adapter", "ViNT (pretrained) + routing adapter"}
    for row in rows:
        assert row["global_steps"] == 2 and row["data_hours"] == 0.01
        assert all(row[key] is None for key in (*EVAL_METRICS, "eval_town", "episodes"))  # empty cells
    assert paper_table(rows) == []  # nothing evaluated


def test_notebook_renders_the_paper_table_and_the_plot(sweep: Path, tmp_path: Path) -> None:
    csv_path = write_csv(collect_rows([sweep]), tmp_path / "results" / "table.csv")
    before = os.environ.get("RESULTS_CSV")
    executed = execute_notebook(csv_path, timeout=120)  # RESULTS_CSV=<csv> for the kernel, restored after
    assert os.environ.get("RESULTS_CSV") == before and executed == csv_path.parent / "analysis.ipynb"
    plot = csv_path.parent / "success_vs_data.png"
    assert plot.is_file() and plot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and plot.stat().st_size > 5000
    import nbformat

    nb = nbformat.read(executed, as_version=4)
    texts, images = [], 0
    for cell in nb.cells:
        for output in cell.get("outputs", []):
            assert output.output_type != "error", output
            texts.append(output.get("text", ""))
            texts.extend(str(v) for k, v in output.get("data", {}).items() if k.startswith("text/"))
            images += "image/png" in output.get("data", {})
    text = "\n".join(texts)
    assert "| Scratch |" in text and "| ViNT |" in text and all(c in text for c in PAPER_COLUMNS)
    assert "ViNT (pretrained) + GPS adapter" in text and "Scratch (image goals)" in text  # the per-job listing
    assert f"plot saved to {plot.name}" in text and images >= 1
    assert str(csv_path.parent) not in text  # a committed copy names no folder of the machine it ran on


@pytest.mark.parametrize("init, freeze, lora, goal, adapter, family, method", [
    ("pretrained", [], False, "image", "image", "ViNT", "ViNT (pretrained)"),
    ("pretrained", [], False, "position", "gps", "ViNT", "ViNT (pretrained) + GPS adapter"),
    ("pretrained", [], False, "routing", "command", "ViNT", "ViNT (pretrained) + routing adapter"),
    ("pretrained", ["obs_encoder", "goal_encoder"], False, "image", "image", "ViNT-FE", "ViNT-FE"),
    ("pretrained", ["backbone"], False, "position", "gps", "ViNT (frozen backbone)",
     "ViNT (frozen backbone) + GPS adapter"),
    ("pretrained", [], True, "image", "image", "ViNT + LoRA", "ViNT + LoRA"),
    ("scratch", [], False, "image", "image", "Scratch", "Scratch (images)"),
    ("scratch", [], False, "position", "gps", "Scratch", "Scratch (GPS)"),
    ("scratch", [], False, "routing", "command", "Scratch", "Scratch (routing)"),
])
def test_legacy_method_labels(init, freeze, lora, goal, adapter, family, method) -> None:
    assert method_family(init, freeze, lora) == family
    assert method_label(family, goal, adapter) == method


def test_adapter_first_whole_model_runs_are_their_own_family() -> None:
    assert method_family("pretrained", [], False, "gps_adapt", adapter_only_steps=400) == "ViNT (adapter first)"
    assert method_label("ViNT (adapter first)", "position", "gps") == "ViNT (adapter first) + GPS adapter"
    # on a frozen backbone the adapter trains alone anyway: still that family
    assert method_family("pretrained", ["backbone"], False, "gps_adapt", adapter_only_steps=400) == \
        "ViNT (frozen backbone)"


def test_paper_table_takes_the_largest_data_size_and_averages_seeds() -> None:
    def row(family, goal, hours, seed, success, in_lane=None):
        return {"kind": "train", "family": family, "goal": goal, "data_hours": hours, "train_hours": hours,
                "seed": seed, "success": success, "in_lane": in_lane}

    rows = [
        row("ViNT", "image", 0.5, 0, 0.2, 0.3), row("ViNT", "image", 1.0, 0, 0.6, 0.8),
        row("ViNT", "image", 1.0, 1, 0.8, 0.9), row("ViNT", "position", 1.0, 0, 0.7),
        row("Scratch", "routing", 0.5, 0, 0.1), {**row("Scratch", "image", 1.0, 0, None)},  # not evaluated
    ]
    table = {r["method"]: r for r in paper_table(rows)}
    assert list(table) == ["Scratch", "ViNT"]  # paper order
    vint = table["ViNT"]
    assert vint["Images success"] == pytest.approx(0.7) and vint["Images in-lane"] == pytest.approx(0.85)
    assert vint["Images hours"] == 1.0 and vint["Images n"] == 2
    assert vint["Positions success"] == pytest.approx(0.7) and vint["Routing success"] is None
    assert table["Scratch"]["Routing success"] == pytest.approx(0.1) and table["Scratch"]["Images success"] is None


def test_paper_table_prefers_the_longest_training_at_the_largest_size() -> None:
    rows = [{"kind": "train", "family": "ViNT", "goal": "position", "data_hours": 0.02, "train_hours": 0.03,
             "seed": seed, "success": success, "global_steps": steps}
            for seed, success, steps in ((0, 0.2, 150), (0, 0.6, 800), (1, 0.8, 800))]
    vint = paper_table(rows)[0]
    assert vint["Positions success"] == pytest.approx(0.7) and vint["Positions n"] == 2
    from vint_adapt.results import success_curves

    ((size, mean, _, n),) = success_curves(rows)["position"]["ViNT"]  # the curves follow the same rule
    assert (size, n) == (0.02, 2) and mean == pytest.approx(0.7)


def _evaluate_first_job_again(sweep: Path, workspace: Path, out: Path, *overrides: str) -> Path:
    """The sweep's first job evaluated again into ``out`` with 2 short episodes in the town the jobs evaluated
    themselves in (eval.env's default, val) and ``overrides``; returns the job."""
    job = sorted(p for p in sweep.iterdir() if (p / "summary.json").is_file())[0]
    run_cli("task=evaluate", f"checkpoint={job}", "env=val", "eval.episodes=2", "eval.max_steps=10",
            "eval.route_length=40", *overrides, "eval.pictures=false", "logger.wandb=false",
            f"paths.cache_dir={workspace / '.cache'}", f"hydra.run.dir={out}", cwd=workspace)
    return job


def test_a_re_evaluation_with_more_episodes_replaces_the_jobs_own(sweep: Path, workspace: Path, tmp_path: Path) -> None:
    again = tmp_path / "eval_again"
    job = _evaluate_first_job_again(sweep, workspace, again)
    trained = json.loads((job / "summary.json").read_text())
    rows = collect_rows([sweep, again])
    assert len(rows) == 4  # still one row per trained model
    row = next(r for r in rows if r["model"] and Path(r["model"]).parent == job.resolve())
    assert row["job_dir"] == str(again) and row["episodes"] == 2 and row["kind"] == "train"
    assert row["task"] == trained["task"] and row["global_steps"] == trained["global_steps"]
    assert row["data_hours"] in HOURS and row["train_hours"] == pytest.approx(trained["train_hours"])
    evaluation = json.loads((again / "summary.json").read_text())["evaluation"]
    assert row["success"] == pytest.approx(evaluation["success"])
    # the other three keep their own 1-episode evaluations
    assert sorted(r["episodes"] for r in rows) == [1, 1, 1, 2]


def test_an_evaluation_at_another_goal_lead_is_a_row_of_its_own(sweep: Path, workspace: Path, tmp_path: Path) -> None:
    nearer = tmp_path / "eval_nearer"
    job = _evaluate_first_job_again(sweep, workspace, nearer, "eval.goal_horizon_s=0.5")
    rows = [r for r in collect_rows([sweep, nearer]) if r["model"] and Path(r["model"]).parent == job.resolve()]
    own_lead = json.loads((job / "summary.json").read_text())["evaluation"]["goal_lead_s"]
    assert sorted(r["goal_lead_s"] for r in rows) == sorted([0.5, own_lead])  # not one replacing the other
    assert {r["episodes"] for r in rows if r["goal_lead_s"] == 0.5} == {2}


def test_an_evaluation_with_temporal_ensembling_is_a_row_of_its_own(sweep: Path, workspace: Path,
                                                                     tmp_path: Path) -> None:
    ensembled = tmp_path / "eval_ensembled"
    job = _evaluate_first_job_again(sweep, workspace, ensembled, "+eval_probe=waypoint_ensemble5")
    rows = [r for r in collect_rows([sweep, ensembled]) if r["model"] and Path(r["model"]).parent == job.resolve()]
    # the job's own evaluation (1 episode) is not replaced by the one with more episodes but another controller
    controllers = [(r["waypoint_ensemble"], r["waypoint_ensemble_decay"], r["episodes"]) for r in rows]
    assert sorted(controllers, key=str) == [(1, None, 1), (5, 0.7, 2)]


def test_an_evaluation_with_other_controller_settings_is_a_row_of_its_own(sweep: Path, workspace: Path,
                                                                           tmp_path: Path) -> None:
    paced = tmp_path / "eval_waypoint_speed"
    job = _evaluate_first_job_again(sweep, workspace, paced, "+eval_probe=waypoint_speed", "eval.lookahead_min=2.5")
    rows = [r for r in collect_rows([sweep, paced]) if r["model"] and Path(r["model"]).parent == job.resolve()]
    controllers = sorted(((r["controller"], r["episodes"]) for r in rows), key=str)
    assert controllers == [("lookahead_min=2.5, speed_from_waypoints=True", 2), (None, 1)]


def test_controller_changes_name_only_the_settings_off_their_defaults() -> None:
    from vint_adapt.results import controller_changes

    assert controller_changes({"config.eval.lookahead_min": 3.0, "config.eval.speed_from_waypoints": False}) is None
    assert controller_changes({}) is None  # an evaluation made before the settings existed: the defaults
    record = {"config.eval.max_lateral_accel": 1.5, "config.eval.waypoint_ensemble": 5,
              "config.eval.waypoint_ensemble_decay": 0.7}  # the ensembling has columns of its own
    assert controller_changes(record) == "max_lateral_accel=1.5"


def test_rows_name_the_goal_window_their_models_trained_on(sweep: Path, tmp_path: Path) -> None:
    from vint_adapt.results import goal_window

    rows = collect_rows([sweep])
    gps = [r for r in rows if r["goal"] == "position"]
    assert gps and {r["goal_window_s"] for r in gps} == {"0.5-1"}  # the position task's default
    # the window travels with the model: its training summary and its evaluation both record it
    job = Path(gps[0]["model"]).parent
    trained = json.loads((job / "train_summary.json").read_text())
    assert trained["goal_options"] == {"min_horizon_s": 0.5, "max_horizon_s": 1.0, "lead_s": 0.75}
    evaluation = json.loads((job / "summary.json").read_text())["evaluation"]
    assert evaluation["goal_options"] == trained["goal_options"] and evaluation["goal_lead_s"] == 0.75
    assert goal_window("position", {"min_horizon_s": 0.5, "max_horizon_s": 1.0}, None) == "0.5-1"
    assert goal_window("position", {}, None) == "1.25-1.75"  # a model that wrote nothing down: the old default
    assert goal_window("routing", None, str(tmp_path / "missing.pt")) == "1.25-1.75"
    # image goals: the goals whose samples trained the actions, the official mask's 1..9 steps of 0.25 s
    assert {r["goal_window_s"] for r in rows if r["goal"] == "image"} == {"0.25-2.25"}
    assert goal_window("image", None, None) == "0.25-2.25"
    assert goal_window("image", None, None, {"max_action_distance": 5, "waypoint_spacing": 2}.get) == "0.5-2"
    assert goal_window(None, None, None) is None


def test_goal_windows_of_one_family_are_kept_apart() -> None:
    def row(window, success):
        return {"kind": "train", "family": "ViNT (frozen encoder)", "goal": "position", "data_hours": 0.06,
                "train_hours": 0.06, "seed": 0, "success": success, "eval_town": "val", "global_steps": 800,
                "backbone": "weights/vint.pt", "lr": 5e-4, "goal_window_s": window}

    table = {r["method"]: r["Positions success"] for r in paper_table([row("0.5-1", 0.9), row("0.75-1.25", 0.7)])}
    assert table == {"ViNT (frozen encoder) [lr 5e-4, trained on goals 0.5-1 s ahead]": pytest.approx(0.9),
                     "ViNT (frozen encoder) [lr 5e-4, trained on goals 0.75-1.25 s ahead]": pytest.approx(0.7)}


def test_a_moved_job_folder_describes_its_own_model(sweep: Path, tmp_path: Path) -> None:
    import shutil

    job = sorted(p for p in sweep.iterdir() if (p / "summary.json").is_file())[0]
    moved = Path(shutil.copytree(job, tmp_path / "moved" / "0"))  # summary.json still names the old path
    (row,) = collect_rows([moved.parent])
    assert row["model"] == str((moved / "model.pt").resolve()) and row["job_dir"] == str(moved)


def test_paper_table_and_curves_never_mix_evaluation_towns() -> None:
    from vint_adapt.results import evaluation_town, success_curves

    def row(town, success, seed):
        return {"kind": "train", "family": "Scratch", "goal": "position", "data_hours": 0.02, "train_hours": 0.03,
                "seed": seed, "success": success, "eval_town": town, "global_steps": 800}

    rows = [row("test", 0.8, 0), row("test", 0.6, 1), row("target", 0.1, 0)]  # a re-evaluation elsewhere
    assert evaluation_town(rows) == "test"
    (scratch,) = paper_table(rows)
    assert scratch["Positions success"] == pytest.approx(0.7) and scratch["Positions n"] == 2
    assert paper_table(rows, town="target")[0]["Positions success"] == pytest.approx(0.1)
    assert success_curves(rows)["position"]["Scratch"][0][3] == 2


def test_recipes_of_one_family_are_kept_apart_only_where_a_family_has_several() -> None:
    from vint_adapt.results import recipe_tag, success_curves

    def row(family, lr, success, seed, adapter_lr=None, hours=0.02):
        return {"kind": "train", "family": family, "goal": "position", "data_hours": hours, "train_hours": hours,
                "seed": seed, "success": success, "eval_town": "test", "global_steps": 800,
                "backbone": "runs/pretrain/model.pt" if family != "Scratch" else None, "lr": lr,
                "adapter_lr": adapter_lr, "colour_jitter": 0.0}

    rows = [row("ViNT (frozen backbone)", 1e-3, 0.4, 0), row("ViNT (frozen backbone)", 1e-3, 0.6, 1),
            row("ViNT (frozen backbone)", 3e-3, 0.8, 0), row("ViNT (frozen backbone)", 3e-3, 0.9, 0, hours=0.01),
            row("Scratch", 5e-4, 0.7, 0), row("Scratch", 5e-4, 0.5, 1), row("ViNT", 1e-4, 0.3, 0, adapter_lr=1e-3)]
    table = {r["method"]: r for r in paper_table(rows)}
    assert list(table) == ["Scratch", "ViNT", "ViNT (frozen backbone) [lr 1e-3]", "ViNT (frozen backbone) [lr 3e-3]"]
    assert table["Scratch"]["Positions success"] == pytest.approx(0.6)  # one recipe: no tag, seeds averaged
    assert table["ViNT (frozen backbone) [lr 1e-3]"]["Positions success"] == pytest.approx(0.5)
    assert table["ViNT (frozen backbone) [lr 3e-3]"]["Positions success"] == pytest.approx(0.8)
    curves = success_curves(rows)["position"]
    assert curves["ViNT (frozen backbone) [lr 3e-3]"] == [(0.01, 0.9, 0.0, 1), (0.02, 0.8, 0.0, 1)]
    assert recipe_tag(rows[-1]) == "lr 1e-4, adapter lr 1e-3"
    assert recipe_tag({"lr": 2.5e-4, "colour_jitter": 0.5}) == "lr 2.5e-4, jitter 0.5"
    assert recipe_tag({"lr": 5e-4, "mirror": 0.5}) == "lr 5e-4, mirror 0.5"
    assert recipe_tag({"lr": 5e-4, "history_dropout": 0.5}) == "lr 5e-4, history dropout 0.5"
    assert recipe_tag({"lr": 1e-4, "cross_drive": 0.5}) == "lr 1e-4, cross-drive goals 0.5"
    assert recipe_tag({"lr": None}) is None
    assert recipe_tag({"lr": 5e-4, "command_rule": "heading"}) == "lr 5e-4, commands by heading"
    assert recipe_tag({"lr": 5e-4, "command_rule": "lateral"}) == "lr 5e-4"  # the paper's rule goes unsaid
    # the shift's return time is said where a shift is on and the time is not the default (0.5 s)
    shift = {"lr": 1e-4, "lateral_shift": 0.5}
    assert recipe_tag({**shift, "lateral_shift_recovery_s": 0.3}) == "lr 1e-4, lateral shift 0.5, return 0.3 s"
    assert recipe_tag({**shift, "lateral_shift_recovery_s": 0.5}) == "lr 1e-4, lateral shift 0.5"
    assert recipe_tag({"lr": 1e-4, "heading_shift": 0.5, "lateral_shift_recovery_s": 0.3}) == (
        "lr 1e-4, heading shift 0.5, return 0.3 s")
    assert recipe_tag({"lr": 1e-4, "lateral_shift_recovery_s": 0.3}) == "lr 1e-4"  # no shift: no return


def test_a_continued_pretraining_row_names_the_backbone_it_made(tmp_path: Path) -> None:
    from vint_adapt.results import record_row

    job = tmp_path / "pretrain_more"
    job.mkdir()
    (job / "model.pt").write_bytes(b"weights")
    record = {"run.kind": "train", "config.task.family": "Pretraining", "config.task.label": "Pretraining",
              "config.task.init": "pretrained", "train.backbone": "vint_adapt/weights/vint_source80.pt"}
    assert record_row(job, record)["backbone"] == str((job / "model.pt").resolve())  # not the one it started from
    adapted = {**record, "config.task.family": "ViNT"}
    assert record_row(job, adapted)["backbone"] == "vint_adapt/weights/vint_source80.pt"


def test_routing_rows_name_their_command_rule(tmp_path: Path) -> None:
    from vint_adapt.results import command_rule
    from vint_adapt.training.build import save_model

    assert command_rule("routing", {"rule": "heading", "threshold": 0.05}, None) == "heading"
    assert command_rule("routing", {"min_horizon_s": 1.25}, None) == "lateral"  # recorded before the rule existed
    assert command_rule("routing", None, str(tmp_path / "missing.pt")) == "lateral"
    assert command_rule("position", {"rule": "heading"}, None) is None
    from vint_adapt.model.vint import ViNT

    model = ViNT(context_size=1, len_traj_pred=2, mha_num_attention_heads=2, mha_num_attention_layers=1)
    path = save_model(tmp_path / "model.pt", model, {"name": "image", "kwargs": {}}, goal="routing",
                      goal_options={"rule": "heading"})
    assert command_rule("routing", None, str(path)) == "heading"  # nothing recorded: the model file says


def test_rows_of_different_backbones_are_never_averaged_together() -> None:
    from vint_adapt.results import success_curves

    def row(family, backbone, success, seed):
        return {"kind": "train", "family": family, "goal": "position", "data_hours": 0.02, "train_hours": 0.03,
                "seed": seed, "success": success, "eval_town": "test", "global_steps": 800, "backbone": backbone}

    one = [row("ViNT", "runs/pretrain/model.pt", 0.4, 0), row("ViNT", "runs/pretrain/model.pt", 0.6, 1),
           row("Scratch", None, 0.7, 0)]
    assert [r["method"] for r in paper_table(one)] == ["Scratch", "ViNT"]  # one backbone: plain family names
    rows = one + [row("ViNT", "runs/pretrain_cj/model.pt", 0.9, 0), row("ViNT-FE", "/ckpt/vint.pth", 0.3, 0)]
    table = {r["method"]: r for r in paper_table(rows)}
    assert list(table) == ["Scratch", "ViNT-FE [vint]", "ViNT [pretrain]", "ViNT [pretrain_cj]"]
    assert table["ViNT [pretrain]"]["Positions success"] == pytest.approx(0.5)
    assert table["ViNT [pretrain_cj]"]["Positions success"] == pytest.approx(0.9)
    assert set(success_curves(rows)["position"]) == set(table)
    zero_shot = {**row("Pretraining", "runs/pretrain_cj/model.pt", 0.3, 0), "goal": "image", "data_hours": None,
                 "train_hours": 0.55}
    assert "Pretraining" in paper_table([*rows, zero_shot])[-1]["method"]  # listed in the table ...
    assert "image" not in success_curves([*rows, zero_shot])  # ... but no point on a target-data curve


def test_written_paths_inside_the_working_directory_are_relative(tmp_path, monkeypatch):
    from vint_adapt.results import portable_path

    monkeypatch.chdir(tmp_path)
    inside, outside = tmp_path / "outputs" / "run" / "model.pt", Path("/elsewhere/model.pt")
    row = {key: None for key in COLUMNS}
    row.update(job_dir=str(inside.parent), model=str(inside), backbone=str(outside), method="m", success=0.5)
    write_csv([row], tmp_path / "t.csv")
    written = read_csv(tmp_path / "t.csv")[0]
    assert written["job_dir"] == "outputs/run" and written["model"] == "outputs/run/model.pt"
    assert written["backbone"] == "/elsewhere/model.pt"  # outside: kept as it is
    assert portable_path(None) is None and portable_path("rel/x") == "rel/x"


def test_committed_tables_combine_with_each_other_keeping_the_evaluation_with_most_episodes(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)

    def row(model, success, episodes, town="test"):
        return {**{key: None for key in COLUMNS}, "job_dir": str(Path(model).parent), "model": model,
                "kind": "train", "family": "Scratch", "method": "Scratch + GPS adapter", "goal": "position",
                "data_hours": 0.06, "seed": 0, "success": success, "episodes": episodes, "eval_town": town}

    first = write_csv([row("outputs/a/model.pt", 0.5, 10), row("outputs/b/model.pt", 0.7, 50)], tmp_path / "one.csv")
    # a later session re-evaluated a with more episodes, and b in another town
    second = write_csv([row("outputs/a/model.pt", 0.6, 50), row("outputs/b/model.pt", 0.2, 50, town="val")],
                       tmp_path / "two.csv")
    rows = collect_rows([first, second])
    assert sorted((r["model"], r["eval_town"], r["success"]) for r in rows) == [
        ("outputs/a/model.pt", "test", 0.6), ("outputs/b/model.pt", "test", 0.7), ("outputs/b/model.pt", "val", 0.2)]
    assert paper_table(rows, town="test")[0]["Positions success"] == pytest.approx(0.65)
    with pytest.raises(FileNotFoundError, match="no such table: .*missing.csv"):
        collect_rows([first, tmp_path / "missing.csv"])
