"""The goal-adapter contract, checked for EVERY registered adapter (built-ins and entry-point plugins).

An adapter is parametrised in as soon as it is registered (``available_adapters()`` at collection time); its
goal examples come from a registered task spec whose ``default_adapter`` is the adapter, through the task
spec's own ``draw_goal`` / ``training_goal`` on a tiny synthetic drive (and ``eval_goal`` for closed loop).
A new adapter without such a task spec fails here, by name.

Contract: builds with ``build_goal_encoder(name, {}, model)`` on a small ViNT; gives a [B, 1, 512] goal token;
gradients of the real training loss reach every adapter parameter, with the backbone frozen (then only the
adapter trains) or not; ``save_model`` + ``load_model`` and ``save_trained_parts`` on a saved base +
``load_model`` rebuild it with identical outputs.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader, Subset

from vint_adapt.config import OptimConfig
from vint_adapt.data import SamplingConfig, ViNTDataset
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.evaluation.goals import batch_goal
from vint_adapt.model.vint import ViNT
from vint_adapt.registry import available_adapters, available_tasks, get_task
from vint_adapt.tasks import GoalContext, TaskSpec
from vint_adapt.training.build import (
    GOAL_PREFIXES,
    build_goal_encoder,
    freeze,
    load_model,
    save_model,
    save_trained_parts,
)
from vint_adapt.training.module import ViNTModule, prepare_goal

ADAPTERS = available_adapters()
SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)
TOKEN = 512
BATCH = 2
H, W = 32, 40  # small frames keep the EfficientNets cheap; any size >= 32 works
# Parameters an adapter holds but never uses in forward, so they can get no gradient. The image encoder
# keeps EfficientNet's classifier head only so official goal_encoder.* checkpoint keys load as they are.
UNUSED_IN_FORWARD: dict[str, tuple[str, ...]] = {"image": ("goal_encoder._fc.",)}


@pytest.fixture(scope="module", autouse=True)
def one_thread():
    """One intra-op thread: these tiny ops are overhead-bound, and two OpenMP threads on a busy 2-core machine
    spin against each other (about 10x slower); restored afterwards for the rest of the session."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@dataclass
class Case:
    name: str
    spec: TaskSpec
    batch: dict[str, Any]  # a collated training batch drawn through the task spec
    eval_goal: Any  # one closed-loop goal from the task spec, batched as the evaluation does


def _spec_for(adapter: str) -> TaskSpec:
    for task in available_tasks():
        spec = get_task(task)()
        if spec.default_adapter == adapter:
            return spec
    pytest.fail(f"adapter {adapter!r}: no registered task spec has default_adapter={adapter!r}, "
                "so there is no goal example to test it with; register one")


def _drive(num_frames: int = 40) -> Trajectory:
    """A left-curving drive at 4 Hz, 0.25 m per frame, with random camera frames."""
    heading = 0.3 + 0.06 * np.arange(num_frames)
    steps = 0.25 * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    position = np.vstack([[0.0, 0.0], np.cumsum(steps[:-1], axis=0)])
    frames = np.random.default_rng(0).integers(0, 256, (num_frames, H, W, 3), dtype=np.uint8)
    return Trajectory("drive", frames, position, heading, metric_waypoint_spacing=0.25, fps=4.0)


@pytest.fixture(scope="module", params=ADAPTERS)
def case(request) -> Case:
    name = request.param
    spec = _spec_for(name)
    traj = _drive()
    dataset = ViNTDataset([traj], spec, SamplingConfig(context_size=SMALL["context_size"], len_traj_pred=SMALL["len_traj_pred"]),
                          seed=3)
    picks = np.linspace(0, len(dataset) - 1, BATCH).round().astype(int).tolist()
    batch = next(iter(DataLoader(Subset(dataset, picks), batch_size=BATCH)))
    curr, goal_time = dataset.samples[picks[0]].curr_time, dataset.samples[picks[0]].curr_time + 6
    ctx = GoalContext(
        ego_position=traj.position[curr], ego_yaw=float(traj.yaw[curr]), goal_position=traj.position[goal_time],
        goal_yaw=float(traj.yaw[goal_time]), normalizer=traj.metric_waypoint_spacing, goal_frame=traj.frames[goal_time],
    )
    single = spec.eval_goal(ctx)
    train_goal = dataset[picks[0]]["goal"]
    assert single.dtype == train_goal.dtype and single.shape == train_goal.shape, (
        f"{name}: eval_goal gives {single.dtype} {tuple(single.shape)}, training_goal {train_goal.dtype} "
        f"{tuple(train_goal.shape)}"
    )
    return Case(name, spec, batch, batch_goal(single))


def _model(case: Case, seed: int = 0) -> ViNT:
    torch.manual_seed(seed)
    model = ViNT(**SMALL)
    model.set_goal_encoder(build_goal_encoder(case.name, {}, model))
    return model


def _inputs(case: Case) -> tuple[torch.Tensor, Any]:
    return normalize_frames(case.batch["obs"]), prepare_goal(case.batch["goal"])


def _outputs(model: ViNT, case: Case) -> list[torch.Tensor]:
    model.eval()
    obs, goal = _inputs(case)
    with torch.no_grad():
        return [model.encode_goal(obs, goal), *model(obs, goal)]


def _is_adapter(name: str) -> bool:
    return name.startswith(GOAL_PREFIXES)


def _perturb(model: ViNT, case: Case) -> None:
    """Move the trainable weights off their init and update BatchNorm statistics, as training would."""
    module = ViNTModule(model).train()  # wholly frozen parts stay in eval mode, as in a run
    with torch.no_grad():
        for param in model.parameters():
            if param.requires_grad:
                param.add_(0.01 * torch.randn_like(param))
        module(case.batch["obs"], case.batch["goal"])


def test_builds_and_gives_one_goal_token(case: Case) -> None:
    model = _model(case)
    assert isinstance(model.goal_encoder.feature_dim, int)
    token, dist, actions = _outputs(model, case)
    assert token.shape == (BATCH, 1, TOKEN) and token.dtype == torch.float32
    assert dist.shape == (BATCH, 1) and actions.shape == (BATCH, SMALL["len_traj_pred"], 4)
    assert all(torch.isfinite(t).all() for t in (token, dist, actions))
    # the closed-loop goal (eval_goal, batched by the evaluation) goes through the same adapter
    obs = normalize_frames(case.batch["obs"][:1])
    with torch.no_grad():
        assert model.encode_goal(obs, case.eval_goal).shape == (1, 1, TOKEN)


@pytest.mark.parametrize("frozen_backbone", [False, True], ids=["unfrozen", "frozen_backbone"])
def test_training_loss_gradients_reach_the_adapter(case: Case, frozen_backbone: bool) -> None:
    model = _model(case)
    if frozen_backbone:
        freeze(model, ["backbone"])
    module = ViNTModule(model).train()
    module._losses(case.batch)["total_loss"].backward()
    unused = UNUSED_IN_FORWARD.get(case.name, ())
    adapter = {n: p for n, p in model.named_parameters() if _is_adapter(n) and not n.startswith(unused)}
    assert adapter, f"{case.name}: the adapter has no parameters"
    for name, param in adapter.items():
        assert param.requires_grad and param.grad is not None and param.grad.abs().sum() > 0, name
    rest = {n: p for n, p in model.named_parameters() if not _is_adapter(n)}
    if frozen_backbone:
        trains = sorted(n for n, p in rest.items() if p.requires_grad or p.grad is not None)
        assert not trains, f"frozen backbone, yet these get gradients: {trains[:5]}"
    else:
        for name in ("obs_encoder._conv_stem.weight", "decoder.sa_decoder.layers.0.linear1.weight",
                     "decoder.output_layers.0.weight", "action_predictor.0.weight"):
            assert rest[name].grad is not None and rest[name].grad.abs().sum() > 0, name


def test_save_model_load_model_round_trip(case: Case, tmp_path: Path) -> None:
    model = _model(case)
    _perturb(model, case)
    expected = _outputs(model, case)
    path = save_model(tmp_path / "model.pt", model, {"name": case.name, "kwargs": {}})
    torch.manual_seed(123)  # the rebuilt adapter starts from other random weights
    loaded = load_model(path)
    assert type(loaded.goal_encoder) is type(model.goal_encoder)
    for got, want in zip(_outputs(loaded, case), expected):
        assert torch.equal(got, want)


@pytest.fixture(scope="module")
def saved_base(tmp_path_factory) -> Path:
    """A 'pretrained backbone': a plain small ViNT (image goal encoder) saved as a vint_adapt model file."""
    torch.manual_seed(7)
    base = ViNT(**SMALL)
    return save_model(tmp_path_factory.mktemp("base") / "base.pt", base, {"name": "image", "kwargs": {}})


@pytest.mark.parametrize("frozen_backbone", [True, False], ids=["frozen_backbone", "unfrozen"])
def test_trained_parts_on_a_saved_base_round_trip(
    case: Case, saved_base: Path, tmp_path: Path, frozen_backbone: bool
) -> None:
    model = load_model(saved_base)
    model.set_goal_encoder(build_goal_encoder(case.name, {}, model))
    if frozen_backbone:
        freeze(model, ["backbone"])
    _perturb(model, case)
    expected = _outputs(model, case)
    spec = {"name": case.name, "kwargs": {}}
    path = save_trained_parts(tmp_path / "trained_parts.pt", model, spec, base=str(saved_base))
    keys = list(torch.load(path, weights_only=True)["state_dict"])
    assert keys and any(k.startswith("goal_encoder.") for k in keys)
    if frozen_backbone:
        # the adapter's weights, plus every BN's statistics (a frozen encoder's may be re-estimated, AdaBN)
        others = [k for k in keys if not _is_adapter(k) and not k.endswith(("running_mean", "running_var"))]
        assert not others, others[:5]
    torch.manual_seed(123)
    loaded = load_model(path)
    assert type(loaded.goal_encoder) is type(model.goal_encoder)
    for got, want in zip(_outputs(loaded, case), expected):
        assert torch.equal(got, want)
    # weights and BatchNorm statistics alike (the step counter is not saved and affects nothing here)
    want_state, got_state = model.state_dict(), loaded.state_dict()
    assert want_state.keys() == got_state.keys()
    for key, value in want_state.items():
        if not key.endswith("num_batches_tracked"):
            assert torch.equal(got_state[key], value), key


def test_adapter_lr_moves_the_adapter_at_its_own_rate(case: Case) -> None:
    """optim.adapter_lr: AdamW's first step moves each weight by about its group's lr (sign of the gradient)."""
    model = _model(case)
    module = ViNTModule(model, OptimConfig(lr=1e-5, adapter_lr=1e-3, weight_decay=0.0, schedule="constant")).train()
    optimizer = module.configure_optimizers()
    assert sorted(g["lr"] for g in optimizer.param_groups) == [1e-5, 1e-3]
    before = {n: p.detach().clone() for n, p in model.named_parameters()}
    module._losses(case.batch)["total_loss"].backward()
    optimizer.step()
    steps = {n: (p.detach() - before[n]).abs().max().item() for n, p in model.named_parameters() if p.grad is not None}
    adapter = [s for n, s in steps.items() if _is_adapter(n)]
    rest = [s for n, s in steps.items() if not _is_adapter(n)]
    assert adapter and rest
    assert max(rest) <= 1.01e-5 and max(adapter) > 5e-4, (max(rest), max(adapter))
    # without adapter_lr there is one group at lr
    plain = ViNTModule(_model(case), OptimConfig(lr=1e-5, schedule="constant")).configure_optimizers()
    assert [g["lr"] for g in plain.param_groups] == [1e-5]
