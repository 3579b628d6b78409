"""Shared fixtures: compose the Hydra config exactly as `graphrl train` would."""

from __future__ import annotations

import copy

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from graphrl.app.main import CONF_DIR  # registers the structured-config schemas

# tests use a coarse oracle grid: the fine one is for real runs (and is cached there)
FAST = ["oracle.resolutions=[101,201]", "progress=false"]

# Hydra takes about 0.2 s per composition, and the configs and schemas do not change while
# the tests run: each set of overrides is composed once, and every call gets a deep copy
# with its own test's oracle cache (composed as a placeholder, where a test's own
# oracle.cache_dir override still takes precedence)
_COMPOSED: dict[tuple[str, tuple[str, ...]], object] = {}
_CACHE_PLACEHOLDER = "/tmp_path_of_the_test/cache"


def _composed(config_name: str, overrides: tuple[str, ...]):
    key = (config_name, overrides)
    if key not in _COMPOSED:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            _COMPOSED[key] = compose(config_name=config_name, overrides=[
                *FAST, f"oracle.cache_dir={_CACHE_PLACEHOLDER}", *overrides])
    return copy.deepcopy(_COMPOSED[key])


@pytest.fixture
def compose_cfg(tmp_path):
    def _compose(*overrides: str, config_name: str = "train"):
        cfg = _composed(config_name, overrides)
        if cfg.oracle.cache_dir == _CACHE_PLACEHOLDER:
            cfg.oracle.cache_dir = str(tmp_path / "cache")
        return cfg
    return _compose


@pytest.fixture
def puddle_task(compose_cfg):
    from graphrl.app.main import build_run_task

    return build_run_task(compose_cfg())


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
