"""Exploratory: AdaBN on the shipped backbone's encoders with target-look frames: does lane perception come back?"""
import numpy as np, torch
from vint_adapt.checkpoint import load_checkpoint, save_checkpoint
from vint_adapt.data.format import load_dataset
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.training.batchnorm import recalibrate_batchnorm
from vint_adapt.training.build import load_model
from torch.nn.modules.batchnorm import _BatchNorm
from vint_adapt.evaluation.offset_probe import run_probe

src = "vint_adapt/weights/vint_source40.pt"
model = load_model(src).eval()
trajs = load_dataset(".cache/datasets/target_0.35h_seed0_v3_f7f4bc89", "train")[:4]  # 4 drives, as the recipes adapt on
rng = np.random.default_rng(0)
pairs = [(t, i) for t, tr in enumerate(trajs) for i in range(len(tr.frames) - 9)]
rng.shuffle(pairs)
pairs = pairs[:1600]
obs = torch.from_numpy(np.stack([trajs[t].frames[i] for t, i in pairs])).permute(0, 3, 1, 2)
goal = torch.from_numpy(np.stack([trajs[t].frames[i + rng.integers(1, 9)] for t, i in pairs])).permute(0, 3, 1, 2)
for name, net, fn in (("obs", model.obs_encoder, lambda b: model.encode_frames(normalize_frames(b[0]))),
                      ("goal", model.goal_encoder, lambda b: model.goal_encoder(normalize_frames(b[0]), normalize_frames(b[1])))):
    norms = [m for m in net.modules() if isinstance(m, _BatchNorm)]
    batches = [(obs[k:k + 96], goal[k:k + 96]) for k in range(0, len(obs), 96)]
    print(name, recalibrate_batchnorm(net, batches, fn, norms))
payload = load_checkpoint(src)
payload["state_dict"] = model.state_dict()
meta = {k: v for k, v in payload.items() if k not in ("state_dict",)}
out = "outputs/s18/zero_shot_adabn/model.pt"
save_checkpoint(out, model.state_dict(), **{k: v for k, v in meta.items() if k not in ("format",)})
for town in ("val",):
    r = run_probe([src, out], town, 15)
    for m, f in r["models"].items():
        print(town, m, "offset", [round(x, 2) for x in f["offset"]["vision_only"]["slope"]],
              "heading", [round(x, 1) for x in f["heading"]["vision_only"]["slope"]], flush=True)
