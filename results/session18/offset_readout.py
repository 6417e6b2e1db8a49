"""Exploratory: can the lane offset be read (ridge, held-out points) from pixels, the encoder's map, its pooled features?"""
import json, sys
import numpy as np, torch
from vint_adapt.evaluation.offset_probe import OffsetScene, probe_points
from vint_adapt.evaluation.runner import make_env
from vint_adapt.evaluation.settings import EvalConfig
from vint_adapt.sim.towns import resolve_town_config
from vint_adapt.probes import probe, _pixels
from vint_adapt.data.transforms import normalize_frames
from vint_adapt.training.build import load_model
from vint_adapt.model.efficientnet import pooled_conv_features

town = sys.argv[1]; models = sys.argv[2:]
env = make_env(resolve_town_config(town), EvalConfig(traffic=False))
scene = OffsetScene(env, 1, 2.0)
points = probe_points(env.town, 80)
rng = np.random.default_rng(0)
frames, offsets, groups = [], [], []
for i, p in enumerate(points):
    scene.enter(p)
    for d in rng.uniform(-1.5, 1.5, 8):
        frames.append(scene.frames(p, float(d))[-1]); offsets.append(d); groups.append(i)
frames = torch.from_numpy(np.stack(frames)).permute(0, 3, 1, 2).contiguous()
y = np.asarray(offsets)[:, None]; groups = np.asarray(groups)
train = groups < int(0.7 * len(points)); test = ~train
def score(x):
    x = x.numpy().astype(np.float64) if torch.is_tensor(x) else x
    return probe(x[train], y[train], x[test], y[test])["r2"]
out = {"town": town, "points": len(points), "samples": len(y), "pixels_16x21": score(_pixels(frames))}
print("pixels", out["pixels_16x21"])
for m in models:
    net = load_model(m).eval().obs_encoder
    with torch.no_grad():
        x = normalize_frames(frames)
        fmap = torch.cat([net.extract_features(x[k:k+64]) for k in range(0, len(x), 64)])
    pooled = fmap.mean((2, 3))
    r = {"map_shape": list(fmap.shape[1:]), "map_flat": score(fmap.flatten(1)), "pooled": score(pooled),
         "rows_pooled": score(fmap.mean(2).flatten(1))}
    out[m] = r; print(m, r, flush=True)
json.dump(out, open(f"results/session18/offset_readout_{town}.json", "w"), indent=1)
