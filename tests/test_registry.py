"""Adapter / task registries: built-ins, errors listing choices, and lazy entry-point discovery."""

import sys
import textwrap

import pytest

from vint_adapt import registry
from vint_adapt.registry import (
    ADAPTERS,
    TASKS,
    UnknownNameError,
    available_adapters,
    available_tasks,
    get_adapter,
    get_task,
    register_adapter,
)


def test_builtins_registered():
    assert {"image", "gps", "command"} <= set(available_adapters())
    assert {"image", "position", "routing"} <= set(available_tasks())
    assert get_task("routing").name == "routing"
    assert callable(get_adapter("gps"))


@pytest.mark.parametrize(("lookup", "kind", "names"), [
    (get_adapter, "adapter", ["command", "gps", "image"]),
    (get_task, "task", ["image", "position", "routing"]),
])
def test_unknown_name_lists_choices(lookup, kind, names):
    with pytest.raises(UnknownNameError) as info:
        lookup("sonar")
    message = str(info.value)
    assert f"unknown {kind} 'sonar'" in message
    assert all(name in message for name in names)
    assert isinstance(info.value, KeyError) and isinstance(info.value, ValueError)


def test_duplicate_registration_rejected():
    with pytest.raises(ValueError, match="already registered"):
        register_adapter("gps")(lambda token_dim: None)


@pytest.fixture
def plugin_on_path(tmp_path, monkeypatch):
    """An installed-looking distribution exposing one adapter and one task through entry points."""
    package = tmp_path / "vint_test_plugin_xyz"
    package.mkdir()
    (package / "__init__.py").write_text(textwrap.dedent("""
        import torch

        class Sonar(torch.nn.Module):
            def __init__(self, token_dim):
                super().__init__()
                self.feature_dim = token_dim
                self.proj = torch.nn.Linear(1, token_dim)

            def forward(self, obs_current, goal):
                return self.proj(goal)

        def build(token_dim, **kwargs):
            return Sonar(token_dim)

        class SonarTask:
            name = "sonar_task"
            default_adapter = "sonar"
    """))
    dist_info = tmp_path / "vint_test_plugin_xyz-0.1.dist-info"
    dist_info.mkdir()
    (dist_info / "METADATA").write_text("Metadata-Version: 2.1\nName: vint-test-plugin-xyz\nVersion: 0.1\n")
    (dist_info / "entry_points.txt").write_text(textwrap.dedent("""
        [vint_adapt.adapters]
        sonar = vint_test_plugin_xyz:build

        [vint_adapt.tasks]
        sonar_task = vint_test_plugin_xyz:SonarTask
    """))
    monkeypatch.syspath_prepend(str(tmp_path))
    ADAPTERS.reset_discovery()
    TASKS.reset_discovery()
    yield "vint_test_plugin_xyz"
    ADAPTERS.reset_discovery()
    TASKS.reset_discovery()
    sys.modules.pop("vint_test_plugin_xyz", None)


def test_entry_point_discovery_is_lazy(plugin_on_path):
    assert "sonar" in available_adapters() and "sonar_task" in available_tasks()
    assert plugin_on_path not in sys.modules  # listed, not imported
    adapter = get_adapter("sonar")(token_dim=6)
    assert adapter.feature_dim == 6
    assert plugin_on_path in sys.modules
    assert get_task("sonar_task").default_adapter == "sonar"
    # Built-ins remain, and an unknown name now lists the plugin too.
    with pytest.raises(UnknownNameError, match="sonar"):
        get_adapter("lidar")


def test_plugin_cannot_shadow_builtin(tmp_path, monkeypatch):
    dist_info = tmp_path / "shadow_plugin-0.1.dist-info"
    dist_info.mkdir()
    (dist_info / "METADATA").write_text("Metadata-Version: 2.1\nName: shadow-plugin\nVersion: 0.1\n")
    (dist_info / "entry_points.txt").write_text("[vint_adapt.adapters]\ngps = not_a_module_anywhere:build\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    ADAPTERS.reset_discovery()
    try:
        assert get_adapter("gps") is registry.ADAPTERS._entries["gps"]
        assert get_adapter("gps").__module__ == "vint_adapt.adapters.gps"
    finally:
        ADAPTERS.reset_discovery()
