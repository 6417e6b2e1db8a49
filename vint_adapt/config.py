"""Structured (dataclass) schemas of the Hydra configuration.

They are registered with Hydra's ConfigStore as ``vint_adapt_schema`` and merged under ``conf/config.yaml``,
so a wrong type (``trainer.max_steps=abc``) or an unknown key fails at composition time with the key named.
"""

from __future__ import annotations

import math
import tempfile
from dataclasses import MISSING, dataclass, field, fields
from enum import StrEnum
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional

from hydra.core.config_store import ConfigStore

from vint_adapt.data.sampling import GoalSampling, TrainingVariation
from vint_adapt.evaluation.settings import EvalConfig
from vint_adapt.model.config import ARCHITECTURES, FREEZE_GROUPS, IMAGE_SIZE, LoraSettings, ViNTConfig

# The choices of the schema's closed-set keys. OmegaConf refuses any other value at composition, naming the key
# and the choices; StrEnum members compare, hash, format and serialise as their plain strings.
class TaskKind(StrEnum):
    """What a job does (``task.kind``)."""

    train = "train"
    collect = "collect"
    evaluate = "evaluate"
    topomap = "topomap"
    simclr = "simclr"  # a self-supervised encoder for backbone.encoder_init=simclr (vint_adapt/training/simclr.py)


class Init(StrEnum):
    """Where a training run's weights start (``task.init``)."""

    pretrained = "pretrained"
    scratch = "scratch"


class Schedule(StrEnum):
    """The learning-rate schedule (``optim.schedule``): warmup then cosine decay, or constant."""

    cosine = "cosine"
    constant = "constant"


class PolicyKind(StrEnum):
    """What ``task=evaluate`` drives (``policy``): a model, or a reference policy."""

    checkpoint = "checkpoint"
    oracle = "oracle"
    straight = "straight"
    autopilot = "autopilot"
    navigate = "navigate"  # a model over a topological map (topomap=): vint_adapt/navigation/navigate.py
    explore = "explore"  # a model exploring towards its goal's position: vint_adapt/navigation/explore.py


class GraphDistance(StrEnum):
    """The temporal distance a topological map's shortcuts are judged by (``graph.distance``)."""

    model = "model"  # ViNT's distance head
    oracle = "oracle"  # the recorded poses (privileged: a reference)


class GraphSource(StrEnum):
    """What a topological map's nodes are recorded from (``graph.source``)."""

    drives = "drives"  # the town's collected autopilot drives (data.pool_hours), shortcuts as graph.distance says
    lanes = "lanes"  # one drive along every lane's centre, no traffic (navigation/topomap.py: lane_map)


class GraphLocalizer(StrEnum):
    """What localises the car on a map while navigating (``graph.localize``)."""

    model = "model"  # ViNT's distance head
    # the node whose image the current frame's pixels differ least from (navigation/pixel_distance.py), its
    # distance in frames from the head: session 24's replay placed the car better by pixels than by any head
    pixels = "pixels"
    # the node whose observation token (ViNT's own encoding of a frame, computed once per node) is nearest the
    # current frame's, in frames by a scale fitted on the map's traversal edges (navigation/feature_distance.py):
    # no forward per candidate. A baseline, not a localiser: on val it placed the car within 2 nodes 0.17 of the
    # steps (the head 0.92; session 34), the tokens carry the road's shape, not the place
    features = "features"
    oracle = "oracle"  # the current pose (privileged: a reference)


class LocalizationTracking(StrEnum):
    """How the localised node is followed from one control step to the next (``graph.tracking``)."""

    window = "window"  # the official rule: the best of the nodes within graph.radius hops of the last one
    belief = "belief"  # a Bayes filter over every node with a forward motion prior (navigation/belief.py)


class NavigationMode(StrEnum):
    """How ``policy=navigate`` reaches the far goal image (``graph.mode``)."""

    graph = "graph"  # localise on the map of the town (topomap=), plan, drive to the next subgoal image
    route = "route"  # the official single-path deployment: a chain of images along the episode's own route
    direct = "direct"  # the far goal image straight to ViNT, no map (the baseline)


@dataclass
class BackboneConfig(ViNTConfig):
    """ViNT constructor arguments (official names) and the weights to start from."""

    # an official ViNT file, a vint_adapt model.pt, or null: with task.init=pretrained, null means "the
    # cached output of the pretrain recipe" (made on demand when task.auto_pretrain is true)
    checkpoint: Optional[str] = None
    fast: bool = True  # swap in the numerically equivalent fast kernels (same keys, same outputs)
    # vint | gnm: GNM (vint_adapt/model/gnm.py) reads context_size, len_traj_pred, learn_angle and
    # obs_encoding_size (1024 in its release) and ignores the Transformer's settings
    arch: str = "vint"
    # task.init=scratch: where the EfficientNet encoders start: scratch | simclr (task=simclr's output, made on
    # demand) | file:<a local encoder state_dict, e.g. ImageNet weights> (vint_adapt/model/encoder_init.py)
    encoder_init: str = "scratch"


@dataclass
class AdapterConfig:
    """The goal-modality adapter (registry name) and its builder keyword arguments."""

    name: Optional[str] = None  # a registered adapter; null = the task spec's default (task.goal's)
    kwargs: Dict[str, Any] = field(default_factory=dict)


@dataclass
class LoraConfig(LoraSettings):
    """peft LoRA on the backbone (``enabled`` by the lora_finetune recipe or ``finetune=lora``)."""

    enabled: bool = False


@dataclass
class DataConfig(TrainingVariation, GoalSampling):
    """Which driving data to use and how ViNT samples are drawn from it (the draw: :class:`GoalSampling`; how
    training items are varied: :class:`TrainingVariation`)."""

    towns: List[str] = field(default_factory=list)  # env configs to read; empty = the selected env
    root: Optional[str] = None  # an existing official-layout dataset instead of collected towns
    metric_waypoint_spacing: Optional[float] = None  # required for users' datasets without our metadata
    pool_hours: float = 0.1  # size of each collected town dataset (cached, shared by all runs)
    hours: Optional[float] = None  # use this much of it (whole trajectories); null = all
    fraction: Optional[float] = None  # or this fraction of the trajectories
    collect_seed: int = 0
    batch_size: int = 16
    # k > 1: batches of runs of k consecutive windows of one trajectory, whose shared context frames the
    # observation encoder sees once per step (same loss per sample, ~2.5x fewer encodes at k=8); 1 = official
    window_group: int = 1
    num_workers: int = 0
    image_size: List[int] = field(default_factory=lambda: list(IMAGE_SIZE))
    feature_cache: bool = True  # a frozen observation encoder runs once per frame, not once per step
    skip_perturbed: bool = True  # no samples whose action label covers an injected steering perturbation
    colour_jitter: float = 0.0  # 0..1: random per-sample colour transform of training frames (data/augment.py)
    # the camera of every town this run collects, reads and (after training) drives: topdown | forward; null =
    # each town's own. model.pt records it, and evaluating that model renders any town with it
    camera: Optional[str] = None


@dataclass
class OptimConfig:
    """AdamW with an optional linear warmup and cosine decay (the paper's recipes)."""

    lr: float = 5e-4
    weight_decay: float = 0.01
    schedule: Schedule = Schedule.cosine
    warmup_epochs: float = 4.0
    min_lr_ratio: float = 0.0
    # peak lr of the goal adapter (goal_encoder + compress_goal_enc) when it differs from lr: a freshly
    # initialised adapter on a pretrained model learns slowly at the backbone's fine-tuning lr; null = lr
    adapter_lr: Optional[float] = None
    bn_calibration_batches: int = 32  # training batches that refill the trained BNs' statistics (0 = off)
    # AdaBN: a frozen observation encoder takes its BN statistics from this run's training frames (as many
    # frames as bn_calibration_batches training batches see) instead of keeping the backbone's; no weight changes
    recalibrate_frozen_bn: bool = False
    # the first N steps train only the goal adapter (the rest held as if frozen: no gradient, eval mode), then
    # everything trainable: linear probing then fine-tuning, so a fresh adapter's early, random gradients
    # never reach the pretrained weights (0 = off)
    adapter_only_steps: int = 0
    # a goal adapter new on a pretrained backbone starts with its tokens scaled to the observation tokens' mean
    # norm (vint_adapt/model/goal_token.py): a fresh adapter's are ~200x smaller, as good as no goal to the decoder
    match_goal_token: bool = True
    # ReDo threshold tau: before the first step, decoder-MLP units whose mean activation on the first training
    # batches is <= tau x their layer's mean get fresh incoming and zero outgoing weights (outputs unchanged;
    # vint_adapt/model/dormant.py). A pretrained decoder has most units dead; null = off
    revive_dormant: Optional[float] = None
    revive_dormant_every: int = 0  # and again every N steps (ReDo's periodic revival, e.g. in pretraining); 0 = once


@dataclass
class TaskConfig:
    """A run recipe: what kind of job, which goal modality, what is initialised and frozen."""

    name: str = "gps_adapt"
    # what the run is, declared by its recipe: the paper-table row (family) and a readable method name (label);
    # results tables read them from each run's record.json, never guess them from the other settings
    family: Optional[str] = None
    label: Optional[str] = None
    kind: TaskKind = TaskKind.train
    goal: str = "position"  # task-spec registry name: image | position | routing | your own
    # keyword arguments of that task spec, added with +, e.g. the position goal's training window:
    # +task.goal_options.min_horizon_s=0.25 +task.goal_options.max_horizon_s=0.75
    goal_options: Dict[str, Any] = field(default_factory=dict)
    init: Init = Init.pretrained
    freeze: List[str] = field(default_factory=list)
    auto_pretrain: bool = True  # make the pretrain backbone on demand when none is configured (nor shipped)
    pretrain_recipe: str = "pretrain"  # the recipe (conf/task/) such an on-demand pretraining runs
    simclr_recipe: str = "simclr"  # the recipe backbone.encoder_init=simclr runs on demand (when not cached)
    evaluate_after: bool = True
    resume: Optional[str] = None  # a Lightning .ckpt to resume from, or "auto" (last.ckpt of this run dir)
    overwrite: bool = False  # a run folder that holds a run: delete its outputs and start again (else refused)
    # a run folder that holds this very run, finished: return its summary instead of running it again (a sweep
    # re-run with task.resume=auto task.skip_done=true resumes its unfinished jobs and skips its finished ones)
    skip_done: bool = False


@dataclass
class TrainerConfig:
    """Passed through to ``lightning.pytorch.Trainer`` (any Trainer argument may be added with ``+``)."""

    max_epochs: int = 5
    max_steps: int = -1
    accelerator: str = "auto"
    devices: Any = 1
    num_nodes: int = 1
    strategy: str = "auto"
    precision: str = "32-true"
    log_every_n_steps: int = 10
    # int = number of batches, float = fraction (Lightning's convention), so these stay untyped
    val_check_interval: Any = None
    # null: an int val_check_interval counts optimizer steps across epochs (validate every N steps)
    check_val_every_n_epoch: Optional[int] = 1
    limit_train_batches: Any = None
    limit_val_batches: Any = None
    gradient_clip_val: Optional[float] = None
    deterministic: bool = False
    enable_progress_bar: bool = True


@dataclass
class LoggerConfig:
    """CSV is always written; wandb runs offline by default (``wandb sync`` later)."""

    wandb: bool = True
    wandb_mode: str = "offline"
    project: str = "vint_adapt"


@dataclass
class GraphConfig:
    """A topological map of the town (``task=topomap``): nodes from recorded traversals, shortcut edges where
    the distance says a node is reachable from another (vint_adapt/navigation/topomap.py)."""

    source: GraphSource = GraphSource.drives
    node_every: int = 8  # frames between nodes along a traversal (2 s at 4 Hz, ~16 m at cruise speed)
    # [frames] a predicted distance below this adds a shortcut edge (maps of drives; a lane map has none)
    shortcut_threshold: float = 4.0
    # model: ViNT's distance head (checkpoint=, image goals); oracle: the recorded poses (privileged, a reference)
    distance: GraphDistance = GraphDistance.model
    # navigating it (policy=navigate, task=navigate)
    mode: NavigationMode = NavigationMode.graph
    localize: GraphLocalizer = GraphLocalizer.model
    # what finds the goal image's node once per episode (null: graph.localize's choice); on a lane map the head
    # put it on the true node in 3 of 10 val episodes, the pixels in 9 of 10 (results/README.md, session 31)
    goal_localize: Optional[GraphLocalizer] = None
    radius: int = 4  # [hops] candidates around the last localised node
    close_threshold: float = 3.0  # [frames] nearer than this, the next node of the path becomes the subgoal
    relocalize_above: float = 15.0  # [frames] the best candidate farther than this: search the whole map
    # localise among the graph.radius nodes either way along the plan while on it (the map's graph.radius hops
    # when off it, or when false): the branches leaving a junction's entry look alike a few metres apart
    follow_plan: bool = False
    # localise every n-th policy step; between, the distance to the localised node counts down a frame a step
    localize_every: int = 1
    tracking: LocalizationTracking = LocalizationTracking.window
    # graph.tracking=belief: nodes scored a step (the most believed), the likelihood's scale [frames]
    # (exp(-distance / temperature)), the share of a moving car's belief that crosses a shortcut edge
    belief_candidates: int = 16
    belief_temperature: float = 2.0
    belief_jump: float = 0.1
    # with graph.follow_plan: the share of the belief moving on from a plan node with several ways on that takes
    # the plan's next node (the car drives the plan; the map's even split between alike branches otherwise)
    belief_plan_share: float = 0.9


@dataclass
class ExploreConfig:
    """``policy=explore`` (``task=explore``): proposed subgoals grounded by ViNT and chosen towards the goal's
    position (vint_adapt/navigation/explore.py); its node spacing and close threshold are ``graph``'s."""

    proposer: str = "bank"  # a registered subgoal proposer (vint_adapt.registry.register_proposer)
    candidates: int = 16  # proposals grounded per decision (one batched forward); 0 = the whole bank
    decide_every: int = 8  # [steps] at most between decisions (also when the subgoal is within close_threshold)
    # [frames] a candidate counts when predicted this far: beyond graph.close_threshold (or it is reached at once),
    # within the distances the head was trained on
    reach_frames: list[float] = field(default_factory=lambda: [4.0, 16.0])
    goal_radius_m: float = 15.0  # within this of the goal position, ViNT is given the goal image itself
    heuristic_weight: float = 1.0  # f = metres to the candidate + this x its straight-line metres to the goal
    exclude_route_m: float = 10.0  # bank frames recorded within this of the episode's route are left out


@dataclass
class SimCLRConfig:
    """``task=simclr``'s objective: NT-Xent over two random views of each frame (vint_adapt/training/simclr.py)."""

    temperature: float = 0.2
    projection_dim: int = 128
    crop_scale: float = 0.5  # a view's crop covers this much of the frame's area, or more
    flip: float = 0.5  # probability of a horizontal flip
    colour_jitter: float = 0.6  # data/augment.py's colour transforms at this strength


@dataclass
class PathsConfig:
    """Where shared caches live (datasets, frame caches, pretrained backbones)."""

    cache_dir: str = "${oc.env:VINT_ADAPT_CACHE,${hydra:runtime.cwd}/.cache}"


@dataclass
class Config:
    """The whole run configuration."""

    task: TaskConfig = field(default_factory=TaskConfig)
    backbone: BackboneConfig = field(default_factory=BackboneConfig)
    adapter: AdapterConfig = field(default_factory=AdapterConfig)
    lora: LoraConfig = field(default_factory=LoraConfig)
    data: DataConfig = field(default_factory=DataConfig)
    optim: OptimConfig = field(default_factory=OptimConfig)
    trainer: TrainerConfig = field(default_factory=TrainerConfig)
    logger: LoggerConfig = field(default_factory=LoggerConfig)
    eval: EvalConfig = field(default_factory=EvalConfig)
    graph: GraphConfig = field(default_factory=GraphConfig)
    explore: ExploreConfig = field(default_factory=ExploreConfig)
    simclr: SimCLRConfig = field(default_factory=SimCLRConfig)
    paths: PathsConfig = field(default_factory=PathsConfig)
    env: Any = None  # a town config (conf/env/*.yaml), validated by vint_adapt.sim.towns.TownConfig
    checkpoint: Optional[str] = None  # task=evaluate: a run directory or model file
    topomap: Optional[str] = None  # policy=navigate / explore: a task=topomap folder of the evaluated town
    policy: PolicyKind = PolicyKind.checkpoint  # task=evaluate: a model (checkpoint=...) or a reference policy
    seed: int = 0


def register_configs() -> None:
    """Register the schema with Hydra, and the ``basename`` resolver experiments name their job folders with
    (``subdir: ${basename:${checkpoint}}``). Idempotent."""
    from omegaconf import OmegaConf

    ConfigStore.instance().store(name="vint_adapt_schema", node=Config)
    if not OmegaConf.has_resolver("basename"):
        OmegaConf.register_new_resolver("basename", lambda path: Path(str(path)).name)


def check_choice(value: str, choices: tuple[str, ...], key: str) -> None:
    """Fail with a message naming ``key`` and the valid choices when ``value`` is not one of them."""
    if value not in choices:
        raise ValueError(f"config key '{key}' = {value!r} is not one of: {', '.join(choices)}")


def _positive(v: Any) -> bool:
    return v > 0


def _non_negative(v: Any) -> bool:
    return v >= 0


def _unit_interval(v: Any) -> bool:
    return 0 <= v <= 1


def _count_or_unlimited(v: Any) -> bool:  # Lightning's -1 = no limit
    return v == -1 or v >= 1


# (key, test, what it needs) for the values the schema's types cannot bound; None always passes (= default)
BOUNDS: tuple[tuple[str, Callable[[Any], bool], str], ...] = (
    ("data.pool_hours", _positive, "> 0"), ("data.hours", _positive, "> 0"),
    ("data.fraction", lambda v: 0 < v <= 1, "in (0, 1]"), ("data.batch_size", _positive, ">= 1"),
    ("data.window_group", _positive, ">= 1"), ("data.num_workers", _non_negative, ">= 0"),
    ("data.waypoint_spacing", _positive, ">= 1"), ("data.min_dist_cat", _non_negative, ">= 0"),
    ("data.max_action_distance", _positive, ">= 1"), ("data.end_slack", _non_negative, ">= 0"),
    ("data.colour_jitter", _unit_interval, "in [0, 1]"), ("data.mirror", _unit_interval, "in [0, 1]"),
    ("data.history_dropout", _unit_interval, "in [0, 1]"), ("data.cross_drive", _unit_interval, "in [0, 1]"),
    ("data.cross_drive_radius_m", _positive, "> 0"), ("data.lateral_shift", _unit_interval, "in [0, 1]"),
    ("data.lateral_shift_max_m", _positive, "> 0"), ("data.lateral_shift_recovery_s", _positive, "> 0"),
    ("data.heading_shift", _unit_interval, "in [0, 1]"), ("data.heading_shift_max_deg", _positive, "> 0"),
    ("data.metric_waypoint_spacing", _positive, "> 0"),
    ("optim.lr", _non_negative, ">= 0"), ("optim.weight_decay", _non_negative, ">= 0"),
    ("optim.warmup_epochs", _non_negative, ">= 0"), ("optim.min_lr_ratio", _unit_interval, "in [0, 1]"),
    ("optim.adapter_lr", _non_negative, ">= 0"), ("optim.bn_calibration_batches", _non_negative, ">= 0"),
    ("optim.adapter_only_steps", _non_negative, ">= 0"), ("optim.revive_dormant", _non_negative, ">= 0"),
    ("optim.revive_dormant_every", _non_negative, ">= 0"),
    ("trainer.max_epochs", _count_or_unlimited, "-1 (no limit) or >= 1"),
    ("trainer.max_steps", _count_or_unlimited, "-1 (no limit) or >= 1"),
    ("trainer.log_every_n_steps", _positive, ">= 1"),
    ("lora.rank", _positive, ">= 1"), ("lora.alpha", _positive, "> 0"), ("lora.dropout", lambda v: 0 <= v < 1, "in [0, 1)"),
    ("eval.episodes", _positive, ">= 1"), ("eval.max_steps", _positive, ">= 1"),
    ("eval.route_length", _positive, "> 0"), ("eval.goal_horizon_s", _positive, "> 0"),
    ("eval.oracle_horizon", _positive, ">= 1"), ("eval.strip_frames", _non_negative, ">= 0"),
    ("eval.lookahead_min", _positive, "> 0"), ("eval.lookahead_time", _non_negative, ">= 0"),
    ("eval.speed_gain", _positive, "> 0"), ("eval.max_lateral_accel", _positive, "> 0"),
    ("eval.min_speed", _non_negative, ">= 0"),
    ("graph.node_every", _positive, ">= 1"), ("graph.shortcut_threshold", _non_negative, ">= 0"),
    ("graph.radius", _non_negative, ">= 0"), ("graph.close_threshold", _non_negative, ">= 0"),
    ("graph.relocalize_above", _non_negative, ">= 0"), ("graph.localize_every", _positive, ">= 1"),
    ("graph.belief_candidates", _positive, ">= 1"), ("graph.belief_temperature", _positive, "> 0"),
    ("graph.belief_jump", _unit_interval, "in [0, 1]"), ("graph.belief_plan_share", _unit_interval, "in [0, 1]"),
    ("simclr.temperature", _positive, "> 0"), ("simclr.projection_dim", _positive, ">= 1"),
    ("simclr.crop_scale", lambda v: 0 < v <= 1, "in (0, 1]"), ("simclr.flip", _unit_interval, "in [0, 1]"),
    ("simclr.colour_jitter", _unit_interval, "in [0, 1]"),
)


def check_bounds(cfg: Any) -> None:
    """Fail on the first value outside its :data:`BOUNDS`, naming the key (and NaN anywhere among them)."""
    from omegaconf import OmegaConf

    for key, test, need in BOUNDS:
        value = OmegaConf.select(cfg, key)
        if value is None:
            continue
        if (isinstance(value, float) and math.isnan(value)) or not test(value):
            raise ValueError(f"{key} must be {need}, got {value}")
    if cfg.data.max_dist_cat <= cfg.data.min_dist_cat:
        raise ValueError(f"data.max_dist_cat must be > data.min_dist_cat, got {cfg.data.max_dist_cat} <= "
                         f"{cfg.data.min_dist_cat}")
    if any(size <= 0 for size in cfg.data.image_size) or len(cfg.data.image_size) != 2:
        raise ValueError(f"data.image_size must be two positive sizes [height, width], got {list(cfg.data.image_size)}")


def _schemas() -> dict[str, type]:
    """Each config section's dataclass (``task`` -> TaskConfig, ...), read off :class:`Config`."""
    return {f.name: f.default_factory for f in fields(Config) if f.default_factory is not MISSING}


def check_known_keys(cfg: Any, check_trainer: bool = True) -> None:
    """Fail on a key no schema declares, e.g. one added with ``+`` (Hydra accepts any): a typo would
    otherwise be ignored, or fail minutes later. ``trainer.*`` may be any ``lightning.pytorch.Trainer``
    argument (read from its signature, so only when ``check_trainer``: jobs that train). ``env`` (a town,
    checked by ``TownConfig``) and ``adapter.kwargs`` (the adapter's own arguments) are open by design."""
    top = {f.name for f in fields(Config)}
    unknown = [key for key in cfg if key not in top]
    for section, schema in _schemas().items():
        if section == "trainer" and not check_trainer:
            continue
        declared = {f.name for f in fields(schema)} | (_trainer_arguments() if section == "trainer" else set())
        unknown += [f"{section}.{key}" for key in cfg[section] if key not in declared]
    if unknown:
        raise ValueError(f"unknown config key(s): {', '.join(unknown)}. Check the spelling against conf/ and "
                         "vint_adapt/config.py (trainer.* takes any lightning.pytorch.Trainer argument)")


def _trainer_arguments() -> set[str]:
    import inspect

    import lightning.pytorch as pl

    return set(inspect.signature(pl.Trainer.__init__).parameters) - {"self"}


def check_writable(path: str | Path, key: str) -> None:
    """Fail naming ``key`` unless a file can be created in ``path`` (made if missing)."""
    try:
        Path(path).mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=path):
            pass
    except OSError as exc:
        raise ValueError(f"{key}={path} cannot be written: {exc.strerror or exc}") from None


def validate(cfg: Any) -> None:
    """Check, before any work starts, what the schema types cannot express: choices, bounds, unknown keys,
    and that the shared cache can be written."""
    from vint_adapt.model.encoder_init import check_encoder_init
    from vint_adapt.sim.towns import CAMERAS

    if cfg.data.camera is not None:
        check_choice(cfg.data.camera, CAMERAS, "data.camera")
    for item in cfg.task.freeze:
        check_choice(item, tuple(FREEZE_GROUPS), "task.freeze")
    if cfg.data.hours is not None and cfg.data.fraction is not None:
        raise ValueError("set at most one of data.hours and data.fraction")
    check_bounds(cfg)
    check_encoder_init(cfg.backbone.encoder_init)
    check_choice(cfg.backbone.arch, ARCHITECTURES, "backbone.arch")
    if cfg.backbone.arch == "gnm" and (cfg.lora.enabled or cfg.backbone.encoder_init != "scratch"):
        raise ValueError("backbone.arch=gnm takes neither LoRA nor backbone.encoder_init (both act on ViNT's "
                         "Transformer and EfficientNets)")
    if cfg.backbone.encoder_init != "scratch" and cfg.task.kind == "train" and cfg.task.init != "scratch":
        raise ValueError(f"backbone.encoder_init={cfg.backbone.encoder_init} starts the encoders of a "
                         f"task.init=scratch run; task '{cfg.task.name}' starts from a whole pretrained backbone")
    check_known_keys(cfg, check_trainer=cfg.task.kind in ("train", "simclr"))
    if cfg.task.kind in ("train", "collect", "topomap", "simclr"):
        check_writable(cfg.paths.cache_dir, "paths.cache_dir")
