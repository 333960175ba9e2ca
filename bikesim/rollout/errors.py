"""The errors of a rollout: bad input, and a rollout that cannot be done."""

from __future__ import annotations

__all__ = ["RolloutError", "RolloutInputError"]


class RolloutInputError(ValueError):
    """Bad input (an unknown env id or policy, an unreadable action file, a bad path);
    ``option`` names the argument at fault (``"policy"``, ``"out"``, ...)."""

    def __init__(self, message: str, option: str | None = None) -> None:
        super().__init__(message if option is None else f"{option}: {message}")
        self.option, self.detail = option, message


class RolloutError(RuntimeError):
    """A rollout that could not be done (a missing optional dependency, no GL for video)."""
