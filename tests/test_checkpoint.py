"""Official checkpoints load safely and exactly; our own format round-trips weights-only."""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import textwrap
import zipfile
from pathlib import Path

import pytest
import torch

from vint_adapt import CheckpointError, ViNT, load_official_checkpoint
from vint_adapt.checkpoint import load_checkpoint, load_state_dict_checked, save_checkpoint
from vint_adapt.safe_pickle import UnsafePickleError

SMALL = dict(context_size=1, len_traj_pred=3, mha_num_attention_heads=2, mha_num_attention_layers=1)

# Writes a checkpoint exactly as the official trainer does: torch.save of a dict holding the whole pickled
# model (its classes under the official module paths), optimizer and scheduler objects.
FORGE = textwrap.dedent(
    """
    import sys, types, torch
    from efficientnet_pytorch import EfficientNet
    from vint_adapt import ViNT
    from vint_adapt.model import vint as ours

    def fake_module(name):
        parts = name.split(".")
        for i in range(1, len(parts) + 1):
            sys.modules.setdefault(".".join(parts[:i]), types.ModuleType(".".join(parts[:i])))
        return sys.modules[name]

    official = {}
    for modname, cls in [("vint_train.models.vint.vint", ours.ViNT),
                         ("vint_train.models.vint.self_attention", ours.MultiLayerDecoder),
                         ("vint_train.models.vint.self_attention", ours.PositionalEncoding)]:
        fake = type(cls.__name__, (cls,), {"__module__": modname})
        setattr(fake_module(modname), cls.__name__, fake)
        official[cls] = fake

    torch.manual_seed(int(sys.argv[3]))
    model = ViNT(**eval(sys.argv[2]))
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-4)
    model(torch.randn(2, 6, 64, 85), torch.randn(2, 3, 64, 85))[1].sum().backward()
    optimizer.step()
    for module in model.modules():
        if type(module) in official:
            module.__class__ = official[type(module)]
        elif isinstance(module, EfficientNet):
            module.__class__ = EfficientNet  # the official goal encoder is a plain EfficientNet
    del model.config  # our own attribute; the official object has only its constructor fields
    torch.save(model.state_dict(), sys.argv[1] + ".reference")
    wrapped = torch.nn.DataParallel(model) if sys.argv[4] == "dp" else model
    scheduler = torch.optim.lr_scheduler.CosineAnnealingLR(optimizer, T_max=10)
    torch.save({"epoch": 3, "model": wrapped, "optimizer": optimizer, "avg_total_test_loss": 0.5,
                "scheduler": scheduler}, sys.argv[1])
    """
)


def _forge(tmp_path: Path, wrap: str, seed: int = 0) -> Path:
    path = tmp_path / f"vint_{wrap}.pth"
    subprocess.run([sys.executable, "-c", FORGE, str(path), repr(SMALL), str(seed), wrap], check=True)
    return path


@pytest.mark.parametrize("wrap", ["plain", "dp"])
def test_forged_official_checkpoint_round_trips_without_official_code(tmp_path: Path, wrap: str) -> None:
    path = _forge(tmp_path, wrap)
    # load in a fresh process where vint_train does not exist and efficientnet_pytorch is blocked
    check = textwrap.dedent(
        """
        import sys, torch
        sys.modules["efficientnet_pytorch"] = None  # importing it now raises: the loader must not need it
        from vint_adapt.checkpoint import load_official_checkpoint
        sd = load_official_checkpoint(sys.argv[1])
        ref = torch.load(sys.argv[1] + ".reference", weights_only=True)
        assert "vint_train" not in sys.modules
        assert list(sd) == list(ref), "key order differs"
        assert all(torch.equal(sd[k], ref[k]) for k in ref), "values differ"
        print("OK", len(sd))
        """
    )
    out = subprocess.run([sys.executable, "-c", check, str(path)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"OK {len(torch.load(str(path) + '.reference', weights_only=True))}"
    # and the loaded weights reproduce the same outputs in a ViNT of ours
    model = ViNT.from_official(str(path), **SMALL).eval()
    reference = ViNT(**SMALL).eval()
    reference.load_state_dict(torch.load(str(path) + ".reference", weights_only=True))
    obs, goal = torch.randn(2, 6, 64, 85), torch.randn(2, 3, 64, 85)
    with torch.no_grad():
        for a, b in zip(model(obs, goal), reference(obs, goal)):
            assert torch.equal(a, b)


def test_official_format_is_refused_by_plain_weights_only_load(tmp_path: Path) -> None:
    path = _forge(tmp_path, "plain")
    with pytest.raises(pickle.UnpicklingError):
        torch.load(path, weights_only=True)


def test_bare_state_dict_is_read(tmp_path: Path) -> None:
    model = ViNT(**SMALL)
    path = tmp_path / "nomad_style.pth"
    torch.save(model.state_dict(), path)
    loaded = load_official_checkpoint(path)
    assert list(loaded) == list(model.state_dict())
    assert all(torch.equal(loaded[k], v) for k, v in model.state_dict().items())


def test_malicious_pickle_is_refused_and_runs_nothing(tmp_path: Path) -> None:
    marker = tmp_path / "pwned"

    class Exploit:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    path = tmp_path / "evil.pth"
    torch.save({"epoch": 1, "model": Exploit()}, path)
    with pytest.raises(UnsafePickleError, match=r"(posix|os)\.system"):
        load_official_checkpoint(path)
    assert not marker.exists()
    with pytest.raises(UnsafePickleError, match="builtins.eval"):
        evil = tmp_path / "evil2.pth"
        with zipfile.ZipFile(evil, "w") as archive:
            archive.writestr("archive/data.pkl", b"cbuiltins\neval\n(V__import__('os').system('touch " +
                             str(marker).encode() + b"')\ntR.")
        load_official_checkpoint(evil)
    assert not marker.exists()


def test_shape_mismatch_names_key_and_shapes(tmp_path: Path) -> None:
    path = tmp_path / "other_horizon.pth"
    torch.save(ViNT(**{**SMALL, "len_traj_pred": 4}).state_dict(), path)
    with pytest.raises(CheckpointError, match=r"action_predictor\.0\.weight: model expects \(12, 32\), .* has \(16, 32\)"):
        ViNT.from_official(str(path), **SMALL)


def test_missing_and_unexpected_keys_are_reported(tmp_path: Path) -> None:
    state = ViNT(**SMALL).state_dict()
    state.pop("dist_predictor.0.bias")
    state["extra.weight"] = torch.zeros(1)
    path = tmp_path / "edited.pth"
    torch.save(state, path)
    with pytest.raises(CheckpointError, match=r"1 missing key\(s\) \[dist_predictor\.0\.bias\].*1 unexpected key\(s\) \[extra\.weight\]"):
        ViNT.from_official(str(path), **SMALL)
    with pytest.warns(UserWarning, match="dist_predictor.0.bias"):
        ViNT.from_official(str(path), strict=False, **SMALL)


def test_not_a_checkpoint_is_a_clear_error(tmp_path: Path) -> None:
    junk = tmp_path / "junk.pth"
    junk.write_bytes(b"not a zip")
    with pytest.raises(CheckpointError, match="junk.pth: not a torch zip checkpoint"):
        load_official_checkpoint(junk)
    with pytest.raises(CheckpointError, match="not found"):
        load_official_checkpoint(tmp_path / "absent.pth")


def test_own_format_is_weights_only_and_rebuilds(tmp_path: Path) -> None:
    model = ViNT(**SMALL).eval()
    path = save_checkpoint(tmp_path / "model.pt", model.state_dict(), model_config=model.config_dict())
    payload = torch.load(path, weights_only=True)  # plain weights-only load works
    assert payload["model_config"]["context_size"] == 1
    rebuilt = ViNT(**load_checkpoint(path)["model_config"]).eval()
    load_state_dict_checked(rebuilt, payload["state_dict"], str(path))
    obs, goal = torch.randn(1, 6, 64, 85), torch.randn(1, 3, 64, 85)
    with torch.no_grad():
        assert torch.equal(model(obs, goal)[1], rebuilt(obs, goal)[1])
    with pytest.raises(CheckpointError, match="format tag"):
        torch.save({"state_dict": {}}, tmp_path / "untagged.pt")
        load_checkpoint(tmp_path / "untagged.pt")


def test_average_checkpoints_writes_the_mean_weights_and_refuses_other_models(tmp_path: Path) -> None:
    from vint_adapt.checkpoint import average_checkpoints

    a = {"w": torch.tensor([1.0, 2.0]), "steps": torch.tensor(3)}
    b = {"w": torch.tensor([3.0, 6.0]), "steps": torch.tensor(5)}
    save_checkpoint(tmp_path / "a.pt", a, task="image_finetune")
    save_checkpoint(tmp_path / "b.pt", b, task="other")
    out = load_checkpoint(average_checkpoints(tmp_path / "soup.pt", [tmp_path / "a.pt", tmp_path / "b.pt"]))
    torch.testing.assert_close(out["state_dict"]["w"], torch.tensor([2.0, 4.0]))
    assert int(out["state_dict"]["steps"]) == 3 and out["task"] == "image_finetune"  # the first file's
    save_checkpoint(tmp_path / "c.pt", {"v": torch.zeros(2)})
    with pytest.raises(CheckpointError, match="names differ"):
        average_checkpoints(tmp_path / "bad.pt", [tmp_path / "a.pt", tmp_path / "c.pt"])
