"""Shared fixtures: compose the Hydra config exactly as `graphrl train` would."""

from __future__ import annotations

import numpy as np
import pytest
from hydra import compose, initialize_config_dir

from graphrl.app.main import CONF_DIR  # registers the structured-config schemas

# tests use a coarse oracle grid: the fine one is for real runs (and is cached there)
FAST = ["oracle.resolutions=[101,201]", "progress=false"]


@pytest.fixture
def compose_cfg(tmp_path):
    def _compose(*overrides: str, config_name: str = "train"):
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            return compose(config_name=config_name,
                           overrides=[*FAST, f"oracle.cache_dir={tmp_path / 'cache'}",
                                      *overrides])
    return _compose


@pytest.fixture
def puddle_task(compose_cfg):
    from graphrl.app.main import build_run_task

    return build_run_task(compose_cfg())


@pytest.fixture
def rng():
    return np.random.default_rng(12345)
