"""Gymnasium registration of ``standup/NaoStandUp-v0`` by entry-point string, without importing the env."""

from __future__ import annotations

import sys

ENV_ID = "standup/NaoStandUp-v0"
ENTRY_POINT = "standup.sim.env:NaoStandUpEnv"


def default_max_episode_steps() -> int:
    """Control steps until the default configuration's time-out ([sim] episode_timeout_s over
    control_dt_s, rounded as ``standup.sim.step.sim_params`` does): the spec's ``max_episode_steps``."""
    from standup.config.load import default_config

    sim = default_config().sim
    return max(1, int(round(sim.episode_timeout_s / sim.control_dt_s)))


def register() -> None:
    """Register the id with Gymnasium (idempotent). Imports gymnasium, not the environment."""
    import gymnasium

    if ENV_ID not in gymnasium.registry:
        gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT, max_episode_steps=default_max_episode_steps())


class _RegisterAfterImport:
    """Finds nothing itself: when ``gymnasium`` is first imported, it lets the other finders load it
    and then registers the id, so ``import standup`` need not import gymnasium."""

    def find_spec(self, name, path=None, target=None):
        if name != "gymnasium":
            return None
        import importlib.util

        sys.meta_path.remove(self)
        spec = importlib.util.find_spec(name)
        if spec is None or spec.loader is None:
            return spec
        exec_module = spec.loader.exec_module

        def exec_and_register(module):
            exec_module(module)
            register()

        spec.loader.exec_module = exec_and_register
        return spec


def register_when_available() -> None:
    """Register now if gymnasium is already imported, at its import if it is installed, else never."""
    if "gymnasium" in sys.modules:
        register()
    else:
        import importlib.util

        if importlib.util.find_spec("gymnasium") is None:
            return
        if not any(isinstance(f, _RegisterAfterImport) for f in sys.meta_path):
            sys.meta_path.insert(0, _RegisterAfterImport())
