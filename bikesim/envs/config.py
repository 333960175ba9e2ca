"""The environments' constructor arguments as dataclasses: one field per argument, its
default, and what it means — the one list that the constructors read, pickling carries, and
the environments' docstring tables are generated from (:func:`argument_table`).

Each field is checked by the environment that reads it (its rule and message are there);
here only the names: :meth:`BicycleEnvConfig.from_arguments` refuses an argument that is not
a field, naming all of them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, TypeVar

from bikesim.model import names

C = TypeVar("C", bound="BicycleEnvConfig")


def _doc(shown: str, meaning: str) -> dict[str, str]:
    """A field's metadata: its default as the table shows it, and its meaning."""
    return {"shown": shown, "meaning": meaning}


@dataclass(frozen=True)
class BicycleEnvConfig:
    """``bikesim/Bicycle-v0``'s arguments (:class:`bikesim.envs.bicycle.BicycleEnv`)."""

    params: Any = field(
        default="benchmark",
        metadata=_doc('"benchmark"', "preset name, .toml/.json path, or WhippleParameters"),
    )
    mode: str | None = field(default=None, metadata=_doc('"exact"', 'contact mode: "exact" or "fast"'))
    timestep: float | None = field(
        default=None, metadata=_doc("None", "[s], 1e-6 to 0.1; None = 0.005 (exact), 0.00025 (fast)")
    )
    frame_skip: int | None = field(
        default=None, metadata=_doc("None", "steps per env step, ≤ 1 s of them; None = 20 ms / timestep")
    )
    task: str = field(default="balance", metadata=_doc('"balance"', '"balance", "heading" or "path"'))
    target_speed: float = field(default=5.0, metadata=_doc("5.0", "[m/s], 0 to 100"))
    initial_speed: float | None = field(default=None, metadata=_doc("None", "[m/s]; None = target speed"))
    reset_noise_scale: float = field(
        default=1.0, metadata=_doc("1.0", "scale of the initial-state noise, 0 to 10")
    )
    reward_weights: Any = field(default=None, metadata=_doc("defaults", "dict or RewardWeights"))
    fall_lean: float = field(default=math.pi / 4, metadata=_doc("π/4", "termination lean [rad]"))
    speed_tolerance: float | None = field(
        default=None, metadata=_doc("None", "[m/s]: terminate this far from the target speed")
    )
    speed_hold: bool = field(
        default=False, metadata=_doc("False", "the pedal by a PI on the speed error, not the action")
    )
    task_options: Any = field(
        default=None, metadata=_doc("None", "the task's options (:data:`~bikesim.envs.tasks.TASK_OPTIONS`)")
    )
    pushes: Any = field(
        default=None, metadata=_doc("None", 'lateral pushes: ``{"impulse": N s, "interval": s}``')
    )
    render_mode: str | None = field(
        default=None, metadata=_doc("None", '"rgb_array", or "human" where there is a display')
    )
    width: int = field(default=640, metadata=_doc("640", "render width [px]"))
    height: int = field(default=480, metadata=_doc("480", "render height [px]"))
    camera_name: str = field(
        default=names.TRACKING_CAMERA, metadata=_doc('"track"', '"track" (follows the bicycle) or "side"')
    )

    @classmethod
    def argument_names(cls) -> list[str]:
        return [f.name for f in dataclasses.fields(cls)]

    @classmethod
    def from_arguments(cls: type[C], arguments: Mapping[str, Any], env_name: str) -> C:
        """The config of keyword ``arguments``; an argument that is no field is a ``ValueError``
        naming every unknown one and listing the arguments of ``env_name``."""
        unknown = sorted(str(k) for k in arguments if k not in cls.argument_names())
        if unknown:
            raise ValueError(
                f"{unknown[0]}: not an argument of {env_name} (unknown: {', '.join(unknown)}); the "
                f"arguments are {', '.join(sorted(cls.argument_names()))}"
            )
        return cls(**arguments)

    def arguments(self) -> dict[str, Any]:
        """The arguments as keywords (the values themselves, not copies)."""
        return {name: getattr(self, name) for name in self.argument_names()}


@dataclass(frozen=True)
class UnmannedEnvConfig(BicycleEnvConfig):
    """``bikesim/UnmannedBicycle-v1``'s arguments (:class:`bikesim.envs.unmanned.UnmannedBicycleEnv`)."""

    params: Any = field(
        default="crescendo",
        metadata=_doc('"crescendo"', "preset name, .toml/.json path, or WhippleParameters"),
    )
    mechanism: Any = field(default=None, metadata=_doc("prototype", ":class:`MechanismParameters`"))
    mechanism_action: str = field(
        default="shift", metadata=_doc('"shift"', '"shift", "rotation" or "efforts" (above)')
    )
    lock_steer: bool = field(
        default=False, metadata=_doc("False", "hold the steer at zero; the steer action is ignored")
    )
    hands_free: bool = field(
        default=False, metadata=_doc("False", "no steer torque (the steer free); steer action ignored")
    )
    zero_mechanism: bool = field(
        default=False, metadata=_doc("False", "the mechanism action ignored: command zero (ablation)")
    )
    initial_lean_range: float | None = field(
        default=None, metadata=_doc("None", "[rad]; start from a uniform lean in ± this")
    )
    cargo: Any = field(
        default=None, metadata=_doc("None", "an off-centre load: a ``Cargo`` or a dict of its fields")
    )


@dataclass(frozen=True)
class UnmannedEnvV0Config(BicycleEnvConfig):
    """``bikesim/UnmannedBicycle-v0``'s arguments (:class:`bikesim.envs.unmanned.UnmannedBicycleEnvV0`)."""

    params: Any = field(
        default="crescendo",
        metadata=_doc('"crescendo"', "preset name, .toml/.json path, or WhippleParameters"),
    )
    mechanism: Any = field(default=None, metadata=_doc("light-4kg", ":class:`MechanismParameters`"))
    lock_steer: bool = field(
        default=False, metadata=_doc("False", "hold the steer at zero; the steer action is ignored")
    )
    initial_lean_range: float | None = field(
        default=None, metadata=_doc("None", "[rad]; start from a uniform lean in ± this")
    )
    zero_tilt: bool = field(default=False, metadata=_doc("False", "the tilt action ignored (ablation)"))


def argument_table(config: type[BicycleEnvConfig], beyond: type[BicycleEnvConfig] | None = None) -> str:
    """The Markdown table of ``config``'s arguments (only those not in ``beyond`` or changed
    from it, when given): argument, default, meaning."""
    base = {f.name: f for f in dataclasses.fields(beyond)} if beyond is not None else {}
    rows = [
        (f"``{f.name}``", f.metadata["shown"], f.metadata["meaning"])
        for f in dataclasses.fields(config)
        if f.name not in base or base[f.name].metadata != f.metadata
    ]
    widths = [max(len(r[i]) for r in [("Argument", "Default", "Meaning"), *rows]) for i in range(3)]

    def line(cells: tuple[str, str, str]) -> str:
        return "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths, strict=True)) + " |"

    return "\n".join(
        [line(("Argument", "Default", "Meaning")), "|" + "|".join("-" * (w + 2) for w in widths) + "|"]
        + [line(r) for r in rows]
    )


#: The line of an env's docstring that :func:`with_argument_table` replaces.
TABLE_MARKER = "<the argument table>"


def with_argument_table(
    doc: str | None, config: type[BicycleEnvConfig], beyond: type[BicycleEnvConfig] | None = None
) -> str:
    """``doc`` with its :data:`TABLE_MARKER` line replaced by :func:`argument_table` (indented
    as the marker is)."""
    assert doc is not None and TABLE_MARKER in doc
    out = []
    for text in doc.splitlines():
        if text.strip() == TABLE_MARKER:
            indent = text[: len(text) - len(text.lstrip())]
            out += [indent + row for row in argument_table(config, beyond).splitlines()]
        else:
            out.append(text)
    return "\n".join(out)
