"""Exploratory: the val town with every rendered frame's brightness scaled (ground 212 -> inside the source range)."""
import sys
import numpy as np
import vint_adapt.sim.camera as camera
from vint_adapt.evaluation.offset_probe import run_probe

for name in ("TopDownCamera",):
    cls = getattr(camera, name)
    original = cls.render
    for factor in map(float, sys.argv[1:]):
        def render(self, *a, _f=factor, **k):
            return np.clip(original(self, *a, **k).astype(np.float32) * _f, 0, 255).astype(np.uint8)
        cls.render = render
        r = run_probe(["vint_adapt/weights/vint_source40.pt"], "val", 15)
        m = r["models"]["vint_adapt/weights/vint_source40.pt"]
        print(factor, "offset", [round(x, 2) for x in m["offset"]["vision_only"]["slope"]],
              "heading", [round(x, 1) for x in m["heading"]["vision_only"]["slope"]], flush=True)
    cls.render = original
