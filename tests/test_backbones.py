"""The shipped backbone: fp16 export with a checked record, used by default only for its own architecture."""

from __future__ import annotations

import json

import pytest
import torch
from omegaconf import OmegaConf

from vint_adapt import ViNT, backbones
from vint_adapt.backbones import export_backbone, read_record, sha256_of, shipped_backbone
from vint_adapt.checkpoint import load_checkpoint
from vint_adapt.training.build import architecture, load_model, save_model

SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)


@pytest.fixture
def exported(tmp_path):
    torch.manual_seed(0)
    model = ViNT(**SMALL).eval()
    source = save_model(tmp_path / "model.pt", model, {"name": "image", "kwargs": {}}, camera="topdown")
    weights = export_backbone(source, name="small", directory=tmp_path / "weights", command="python -m x", steps=7)
    return model, weights, tmp_path / "weights"


def test_export_writes_fp16_weights_a_record_with_the_sha256_and_loads_back(exported):
    model, weights, directory = exported
    payload = load_checkpoint(weights)
    floats = [v for v in payload["state_dict"].values() if v.is_floating_point()]
    assert floats and all(v.dtype == torch.float16 for v in floats)
    record = read_record("small", directory)
    assert record["sha256"] == sha256_of(weights) and record["bytes"] == weights.stat().st_size
    assert record["command"] == "python -m x" and record["steps"] == 7 and record["camera"] == "topdown"
    loaded = load_model(weights)
    assert all(p.dtype == torch.float32 for p in loaded.parameters())
    x, g = torch.randn(2, 6, 64, 85), torch.randn(2, 3, 64, 85)
    with torch.no_grad():
        a, b = model(x, g), loaded(x, g)
    assert torch.allclose(a[1], b[1], atol=2e-2) and torch.allclose(a[0], b[0], rtol=2e-2, atol=0.05)


def test_shipped_backbone_only_for_its_architecture_and_refuses_a_changed_file(exported):
    model, weights, directory = exported
    arch = model.config_dict()
    assert shipped_backbone(arch, "small", directory) == weights
    assert shipped_backbone({**arch, "context_size": 5}, "small", directory) is None
    assert shipped_backbone(arch, "absent", directory) is None
    data = bytearray(weights.read_bytes())
    data[-100] ^= 0xFF
    weights.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="sha256"):
        shipped_backbone(arch, "small", directory)


def test_export_refuses_a_file_over_the_size_limit(tmp_path, monkeypatch):
    model = ViNT(**SMALL)
    source = save_model(tmp_path / "model.pt", model, {"name": "image", "kwargs": {}})
    monkeypatch.setattr(backbones, "MAX_SHIPPED_BYTES", 1000)
    with pytest.raises(ValueError, match="over the"):
        export_backbone(source, name="big", directory=tmp_path)
    assert not (tmp_path / "big.pt").exists() and not (tmp_path / "big.json").exists()


def test_a_pretrained_run_without_a_checkpoint_starts_from_the_shipped_backbone(exported, monkeypatch):
    from vint_adapt.train import pretrained_backbone

    model, weights, directory = exported
    monkeypatch.setattr(backbones, "WEIGHTS_DIR", directory)
    monkeypatch.setattr(backbones, "SHIPPED_NAME", "small")
    cfg = OmegaConf.create({"backbone": {**model.config_dict(), "checkpoint": None},
                            "task": {"auto_pretrain": False}, "paths": {"cache_dir": "unused"}})
    assert architecture(cfg.backbone) == model.config_dict()
    assert pretrained_backbone(cfg) == str(weights)
    cfg.backbone.checkpoint = "/some/other.pt"
    assert pretrained_backbone(cfg) == "/some/other.pt"


def test_the_committed_backbone_matches_its_record():
    record = read_record()
    if record is None:
        pytest.skip("no backbone shipped yet")
    weights, _ = backbones.shipped_paths()
    assert sha256_of(weights) == record["sha256"] and weights.stat().st_size <= backbones.MAX_SHIPPED_BYTES
    assert shipped_backbone(record["model_config"]) == weights
    assert json.loads(json.dumps(record)) == record
