"""Exploratory: the val town with one look component taken from a source town at a time."""
import dataclasses, sys
from vint_adapt.evaluation.offset_probe import run_probe
from vint_adapt.sim.towns import resolve_town_config
from vint_adapt.sim.town_generator import generated_town

base = resolve_town_config("val")
src = generated_town(int(sys.argv[1]))
for keys in (("offroad_color",), ("road_color",), ("lane_line_color", "centre_line_color"), ("texture",)):
    town = dataclasses.replace(base, name="val_part", **{k: getattr(src, k) for k in keys})
    m = run_probe(["vint_adapt/weights/vint_source40.pt"], town, 15)["models"]["vint_adapt/weights/vint_source40.pt"]
    print(keys, [getattr(src, k) for k in keys], "offset", [round(x, 2) for x in m["offset"]["vision_only"]["slope"]],
          "heading", [round(x, 1) for x in m["heading"]["vision_only"]["slope"]], flush=True)
