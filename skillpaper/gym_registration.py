"""Registration of the Gymnasium id ``skillpaper/SelectiveExplorationGrid-v0``, run by
``import skillpaper``.

Like other Gymnasium environment packages, a plain ``import skillpaper`` registers the id::

    import gymnasium as gym
    import skillpaper  # noqa: F401  (registers the id)

    env = gym.make("skillpaper/SelectiveExplorationGrid-v0", layout_seed=0)

and ``gym.make("skillpaper:skillpaper/SelectiveExplorationGrid-v0")`` imports the package
itself, so it works with no import at all. The entry point is a string: the environment
module :mod:`skillpaper.gym_env` is imported only when an environment is made. This module
imports nothing of the package, and registering costs only the import of ``gymnasium``.
"""

from __future__ import annotations

__all__ = ["ENV_ID", "ENTRY_POINT", "register"]

#: The registered id.
ENV_ID = "skillpaper/SelectiveExplorationGrid-v0"

#: Where Gymnasium finds the environment class when the id is made.
ENTRY_POINT = "skillpaper.gym_env:SelectiveExplorationGridEnv"


def register() -> bool:
    """Register :data:`ENV_ID` with Gymnasium unless it is registered already (a second
    import or a reload of the package registers nothing and warns about nothing). Returns
    whether this call registered it; ``False`` also when gymnasium is not installed."""
    try:
        import gymnasium
    except ImportError:  # pragma: no cover - gymnasium is a dependency of the package
        return False
    if ENV_ID in gymnasium.registry:
        return False
    gymnasium.register(id=ENV_ID, entry_point=ENTRY_POINT)
    return True
