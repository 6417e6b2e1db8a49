"""Task specs (image / position / routing) in training and evaluation, and the gps / command adapters."""

import numpy as np
import pytest
import torch
from torch.utils.data import DataLoader

from vint_adapt.data import ViNTDataset
from vint_adapt.data.sampling import Sample, SamplingConfig, build_goals_index, sample_rng
from vint_adapt.data.trajectory import Trajectory
from vint_adapt.registry import available_adapters, get_adapter, get_task
from vint_adapt.tasks import GoalContext
from vint_adapt.tasks.routing import COMMAND_NAMES, LEFT, RIGHT, STRAIGHT, command_from_heading, command_from_lateral

FPS, STEP = 4.0, 0.25  # 4 Hz, 0.25 m per frame = metric_waypoint_spacing


def _arc(turn_per_frame: float, num_frames: int = 40, heading0: float = 0.8) -> Trajectory:
    """World-frame drive at 1 m/s whose heading changes by ``turn_per_frame`` rad per frame (CCW = left)."""
    heading = heading0 + turn_per_frame * np.arange(num_frames)
    steps = STEP * np.stack([np.cos(heading), np.sin(heading)], axis=1)
    position = np.vstack([[0.0, 0.0], np.cumsum(steps[:-1], axis=0)]) + np.array([5.0, -3.0])
    frames = np.zeros((num_frames, 4, 5, 3), dtype=np.uint8)
    return Trajectory("arc", frames, position, heading, metric_waypoint_spacing=STEP, fps=FPS)


def _items(task_name: str, traj: Trajectory):
    dataset = ViNTDataset([traj], get_task(task_name)(), seed=1)
    return dataset, [dataset[i] for i in range(len(dataset))]


def test_window_frames_round_half_up():
    task = get_task("position")()
    assert task.window_frames(4.0) == (2, 4)
    assert task.window_frames(10.0) == (5, 10)
    assert get_task("position")(min_horizon_s=0.75, max_horizon_s=1.25).window_frames(10.0) == (8, 13)
    assert get_task("position")(min_horizon_s=0.1, max_horizon_s=0.1).window_frames(4.0) == (1, 1)


def test_gps_goals_in_ego_frame_and_time_window():
    dataset, items = _items("position", _arc(0.0))
    offsets = set()
    for item in items:
        goal = item["goal"]
        assert goal.dtype == torch.float32 and goal.shape == (2,)
        # Straight drive heading 0.8 rad: ego-frame goal is straight ahead (a world-frame one would not be).
        assert abs(goal[1].item()) < 1e-5
        offset = round(goal[0].item())  # 1 normalised unit per frame
        assert goal[0].item() == pytest.approx(offset, abs=1e-5)
        assert item["dist_label"].item() == offset
        assert item["action_mask"].item() == 1.0
        torch.testing.assert_close(item["goal_pos"], goal)
        offsets.add(offset)
    assert offsets == {2, 3, 4}  # 0.5-1.0 s at 4 Hz, no negatives


def test_goal_options_set_the_training_window_and_a_wrong_one_is_named():
    from omegaconf import OmegaConf

    from vint_adapt.train import goal_task

    cfg = OmegaConf.create({"task": {"goal": "position", "goal_options": {"min_horizon_s": 1.25,
                                                                           "max_horizon_s": 1.75}}})
    task = goal_task(cfg)
    assert task.window_frames(4.0) == (5, 7) and task.goal_lead_s == 1.5
    dataset = ViNTDataset([_arc(0.0)], task, seed=1)
    assert {round(dataset[i]["goal"][0].item()) for i in range(len(dataset))} == {5, 6, 7}
    assert goal_task(OmegaConf.create({"task": {"goal": "position"}})).window_frames(4.0) == (2, 4)
    assert type(task)(**task.options()).options() == task.options() == {"min_horizon_s": 1.25, "max_horizon_s": 1.75,
                                                                           "lead_s": 1.5}
    routing = get_task("routing")(threshold=0.3)
    assert type(routing)(**routing.options()).threshold == 0.3 and get_task("image")().options() == {}
    cfg.task.goal_options = {"horizon": 1.0}
    with pytest.raises(ValueError, match=r"task.goal_options .*horizon.* do not fit the 'position' goal"):
        goal_task(cfg)


def test_gps_goal_clipped_to_trajectory_end():
    traj = _arc(0.0, num_frames=20)
    task = get_task("position")()
    sample = Sample(traj_index=0, curr_time=17, max_goal_dist=2)
    times = {task.draw_goal(sample_rng(0, 0, i), sample, [traj], build_goals_index([20]), SamplingConfig()).goal_time
             for i in range(50)}
    assert times == {19}


@pytest.mark.parametrize(
    ("turn", "command", "sign"), [(0.08, LEFT, 1), (-0.08, RIGHT, -1), (0.0, STRAIGHT, 0)]
)
def test_turns_give_lateral_sign_and_command(turn, command, sign):
    traj = _arc(turn)
    _, position_items = _items("position", traj)
    _, routing_items = _items("routing", traj)
    for pos_item, route_item in zip(position_items, routing_items):
        lateral = pos_item["goal"][1].item()
        if sign:
            assert np.sign(lateral) == sign and abs(lateral) > 0.05
        else:
            assert abs(lateral) <= 0.05
        assert route_item["goal"].dtype == torch.int64 and route_item["goal"].shape == ()
        assert route_item["goal"].item() == command
    assert COMMAND_NAMES[command] == {LEFT: "left", RIGHT: "right", STRAIGHT: "straight"}[command]


def test_command_thresholds():
    assert [command_from_lateral(y) for y in (0.06, -0.06, 0.04, -0.04, 0.05, -0.05)] == [
        LEFT, RIGHT, STRAIGHT, STRAIGHT, STRAIGHT, STRAIGHT
    ]


def _sidestep(drift_per_frame: float, num_frames: int = 40, heading: float = 0.8) -> Trajectory:
    """A drive that keeps its heading while drifting sideways (+ = left) each frame: a lane change or the
    recovery towards a lane centre, with no turn of the road."""
    forward = np.array([np.cos(heading), np.sin(heading)])
    left = np.array([-np.sin(heading), np.cos(heading)])
    t = np.arange(num_frames)[:, None]
    position = STEP * t * forward + drift_per_frame * t * left
    frames = np.zeros((num_frames, 4, 5, 3), dtype=np.uint8)
    return Trajectory("sidestep", frames, position, np.full(num_frames, heading), metric_waypoint_spacing=STEP,
                      fps=FPS)


def test_heading_commands_say_where_the_road_goes_not_where_the_car_sits():
    assert [command_from_heading(a) for a in (0.31, -0.31, 0.29, -0.29, 2 * np.pi + 0.4)] == [
        LEFT, RIGHT, STRAIGHT, STRAIGHT, LEFT]
    heading_rule = get_task("routing")(rule="heading")
    for traj, lateral_rule_says, heading_rule_says in ((_sidestep(0.05), LEFT, STRAIGHT),
                                                       (_sidestep(-0.05), RIGHT, STRAIGHT),
                                                       (_arc(0.1), LEFT, LEFT), (_arc(-0.1), RIGHT, RIGHT)):
        _, paper = _items("routing", traj)
        by_heading = [ViNTDataset([traj], heading_rule, seed=1)[i]["goal"].item() for i in range(len(paper))]
        assert {item["goal"].item() for item in paper} == {lateral_rule_says}
        assert set(by_heading) == {heading_rule_says}
    assert type(heading_rule)(**heading_rule.options()).rule == "heading"
    with pytest.raises(ValueError, match="routing rule must be one of"):
        get_task("routing")(rule="nearest")


def test_heading_rule_eval_goal_matches_training_goal():
    traj = _arc(0.1)
    task = get_task("routing")(rule="heading")
    dataset = ViNTDataset([traj], task, seed=3)
    for index in range(0, len(dataset), 3):
        sample = dataset.samples[index]
        draw = task.draw_goal(sample_rng(3, 0, index), sample, [traj], dataset.goals_index, dataset.config)
        assert draw.curr_time == sample.curr_time
        ctx = GoalContext(ego_position=traj.position[sample.curr_time], ego_yaw=float(traj.yaw[sample.curr_time]),
                          goal_position=traj.position[draw.goal_time], goal_yaw=float(traj.yaw[draw.goal_time]),
                          normalizer=STEP)
        assert task.eval_goal(ctx).item() == dataset[index]["goal"].item() == LEFT


def test_eval_goal_matches_training_goal():
    traj = _arc(0.08)
    dataset = ViNTDataset([traj], get_task("position")(), seed=2)
    routing = get_task("routing")()
    for index in range(0, len(dataset), 4):
        sample = dataset.samples[index]
        goal = dataset[index]["goal"]
        draw = dataset.task.draw_goal(sample_rng(2, 0, index), sample, [traj], dataset.goals_index, dataset.config)
        ctx = GoalContext(
            ego_position=traj.position[sample.curr_time], ego_yaw=float(traj.yaw[sample.curr_time]),
            goal_position=traj.position[draw.goal_time], goal_yaw=float(traj.yaw[draw.goal_time]),
            normalizer=traj.metric_waypoint_spacing * dataset.config.waypoint_spacing,
        )
        torch.testing.assert_close(dataset.task.eval_goal(ctx), goal)
        assert routing.eval_goal(ctx).item() == LEFT


def test_eval_goal_frame_convention():
    # Facing north at the origin, a goal 3 m north and 1 m west is ahead and to the left.
    ctx = GoalContext(np.zeros(2), np.pi / 2, np.array([-1.0, 3.0]), np.pi / 2, normalizer=0.5)
    torch.testing.assert_close(get_task("position")().eval_goal(ctx), torch.tensor([6.0, 2.0]))
    assert get_task("routing")().eval_goal(ctx).item() == LEFT
    ctx = GoalContext(np.zeros(2), np.pi / 2, np.array([1.0, 3.0]), np.pi / 2, normalizer=0.5)
    assert get_task("routing")().eval_goal(ctx).item() == RIGHT


def test_image_task_eval_goal():
    frame = np.zeros((4, 5, 3), dtype=np.uint8)
    frame[..., 1] = 7
    ctx = GoalContext(np.zeros(2), 0.0, np.ones(2), 0.0, normalizer=0.25, goal_frame=frame)
    goal = get_task("image")().eval_goal(ctx)
    assert goal.shape == (3, 4, 5) and goal.dtype == torch.uint8 and goal[:, 0, 0].tolist() == [0, 7, 0]
    with pytest.raises(ValueError, match="goal_frame"):
        get_task("image")().eval_goal(GoalContext(np.zeros(2), 0.0, np.ones(2), 0.0, normalizer=0.25))


def test_default_adapters_exist():
    defaults = {name: get_task(name).default_adapter for name in ("image", "position", "routing")}
    assert defaults == {"image": "image", "position": "gps", "routing": "command"}
    assert set(defaults.values()) <= set(available_adapters())


def _check_adapter(adapter, goal, token_dim, obs):
    out = adapter(obs, goal)
    assert out.shape == (goal.shape[0], token_dim) and adapter.feature_dim == token_dim
    torch.testing.assert_close(adapter(torch.randn_like(obs), goal), out)  # observation is ignored
    out.square().sum().backward()
    return out


def test_gps_adapter_shapes_and_gradients():
    adapter = get_adapter("gps")(token_dim=32, latent_dim=50)
    obs = torch.randn(4, 3, 8, 8)
    goal = torch.tensor([[5.0, 0.0], [6.0, 1.0], [7.0, -1.0], [5.5, 0.2]])
    out = _check_adapter(adapter, goal, 32, obs)
    assert not torch.allclose(out[0], out[1])  # the goal matters
    for name, param in adapter.named_parameters():
        assert param.grad is not None and param.grad.abs().sum() > 0, name
    assert get_adapter("gps")(token_dim=16).latent.shape == (3000,)


@pytest.mark.parametrize("seed", [0, 1])
def test_gps_goal_is_not_drowned_by_the_latent_at_init(seed):
    """Goals 2 normalised units apart give tokens that differ by a large share of their size. With a
    unit-variance 3000-d latent the share was ~4 % and fine-tuned policies learnt to ignore the goal."""
    torch.manual_seed(seed)
    adapter = get_adapter("gps")(token_dim=512)
    tokens = adapter(None, torch.tensor([[4.0, 1.0], [4.0, -1.0]]))
    assert (tokens[0] - tokens[1]).norm() > 0.15 * tokens.norm(dim=1).mean()


def test_command_adapter_shapes_and_gradients():
    adapter = get_adapter("command")(token_dim=24, latent_dim=40, hidden_dim=64)
    obs = torch.randn(3, 3, 8, 8)
    goal = torch.tensor([LEFT, STRAIGHT, LEFT])
    out = _check_adapter(adapter, goal, 24, obs)
    assert torch.allclose(out[0], out[2]) and not torch.allclose(out[0], out[1])
    grad = adapter.latents.weight.grad
    assert grad[LEFT].abs().sum() > 0 and grad[STRAIGHT].abs().sum() > 0 and grad[RIGHT].abs().sum() == 0
    assert all(p.grad is not None for p in adapter.mlp.parameters())
    assert adapter.latents.num_embeddings == 3


def test_batches_feed_their_default_adapters():
    for task_name, turn in (("position", 0.08), ("routing", -0.08)):
        task = get_task(task_name)()
        dataset = ViNTDataset([_arc(turn)], task)
        batch = next(iter(DataLoader(dataset, batch_size=4)))
        adapter = get_adapter(task.default_adapter)(token_dim=8, latent_dim=10)
        assert adapter(batch["obs"][:, -3:].float(), batch["goal"]).shape == (4, 8)
