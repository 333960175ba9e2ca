"""What the environments accept beyond their constructor arguments, checked: ``reset``'s
options, the render size, and an offscreen renderer that says how to get one when the GL
backend is missing."""

from __future__ import annotations

import dataclasses
import math
import os
import sys
from collections.abc import Mapping, Sequence
from typing import Any

from bikesim.model import names
from bikesim.parameters import SPEED_MAX
from bikesim.states import UprightState

#: The keys of ``env.reset(options=...)`` (the unmanned bicycle's reset reads the same).
RESET_OPTIONS = ("initial_state",)
#: Largest initial lean and steer rate [rad/s] an ``initial_state`` may have (the observation bounds).
MAX_INITIAL_RATE = 100.0
#: Longest control period ``frame_skip`` × timestep [s] (a step that long is no control loop,
#: and a huge ``frame_skip`` would make one ``env.step`` run for hours).
MAX_CONTROL_PERIOD = 1.0


def check_frame_skip(frame_skip: object, timestep: float) -> int:
    """``frame_skip``: an integer ≥ 1 whose control period ``frame_skip`` × ``timestep`` is at
    most :data:`MAX_CONTROL_PERIOD`; ``ValueError`` naming it otherwise."""
    top = max(1, int(MAX_CONTROL_PERIOD / timestep + 1e-9))
    if isinstance(frame_skip, bool) or not isinstance(frame_skip, int) or not 1 <= frame_skip <= top:
        raise ValueError(
            f"frame_skip: must be an integer in [1, {top}] (a control period of at most "
            f"{MAX_CONTROL_PERIOD:g} s at the timestep {timestep:g} s), got {frame_skip!r}"
        )
    return frame_skip


def initial_state_option(options: Mapping[str, Any] | None, fall_lean: float) -> UprightState | None:
    """The ``initial_state`` of ``reset``'s options (an :class:`~bikesim.states.UprightState` or a
    dict of its fields), checked; None when not given.  Unknown keys, a state of another type,
    a non-finite field, a speed outside [0, 100] m/s, a lean past the fall lean or a rate beyond
    ±100 rad/s are a ``ValueError`` naming the key."""
    if options is None:
        return None
    if not isinstance(options, Mapping):
        raise ValueError(f"options: must be a dict, got {type(options).__name__}")
    unknown = sorted(str(k) for k in options if k not in RESET_OPTIONS)
    if unknown:
        raise ValueError(f"options: unknown key {unknown[0]!r}; the keys are {', '.join(RESET_OPTIONS)}")
    if "initial_state" not in options:
        return None
    state = options["initial_state"]
    if isinstance(state, Mapping):
        names = [f.name for f in dataclasses.fields(UprightState)]
        extra = sorted(str(k) for k in state if k not in names)
        if extra:
            raise ValueError(
                f"options['initial_state']: unknown field {extra[0]!r}; the fields are {', '.join(names)}"
            )
        state = UprightState(**state)
    if not isinstance(state, UprightState):
        raise ValueError(
            f"options['initial_state']: must be an UprightState or a dict, got {type(state).__name__}"
        )
    for f in dataclasses.fields(state):
        value = getattr(state, f.name)
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise ValueError(f"options['initial_state'].{f.name}: must be a finite number, got {value!r}")
    if not 0.0 <= state.speed <= SPEED_MAX:
        raise ValueError(
            f"options['initial_state'].speed: must be in [0, {SPEED_MAX:g}] m/s, got {state.speed!r}"
        )
    if not abs(state.lean) < fall_lean:
        raise ValueError(f"options['initial_state'].lean: must satisfy |lean| < fall_lean = {fall_lean:g}")
    for name in ("lean_rate", "steer_rate"):
        if abs(getattr(state, name)) > MAX_INITIAL_RATE:
            raise ValueError(
                f"options['initial_state'].{name}: must satisfy |{name}| <= {MAX_INITIAL_RATE:g} rad/s"
            )
    return state


def speed_option(name: str, value: object) -> float:
    """A speed argument [m/s]: a finite number in [0, 100]."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not 0.0 <= value <= SPEED_MAX:
        raise ValueError(f"{name}: must be a number in [0, {SPEED_MAX:g}] m/s, got {value!r}")
    return float(value)


def check_episode_options(
    target_speed: object, reset_noise_scale: object, fall_lean: object, speed_hold: object
) -> None:
    """The target speed (:func:`speed_option`), the reset noise's scale (a number in [0, 10]),
    the fall lean (in (0, π/2) rad) and ``speed_hold`` (a bool); ``ValueError`` naming the
    argument otherwise."""
    speed_option("target_speed", target_speed)
    if not isinstance(speed_hold, bool):
        raise ValueError(f"speed_hold: must be True or False, got {speed_hold!r}")
    for key, value, top in (
        ("reset_noise_scale", reset_noise_scale, 10.0),
        ("fall_lean", fall_lean, math.pi / 2),
    ):
        if not (isinstance(value, int | float) and math.isfinite(value) and 0 <= value <= top):
            raise ValueError(f"{key}: must be a number in [0, {top:g}], got {value!r}")
    assert isinstance(fall_lean, int | float)
    if not 0 < fall_lean < math.pi / 2:
        raise ValueError(f"fall_lean: must be in (0, pi/2), got {fall_lean!r}")


def has_display() -> bool:
    """Whether a window can be opened for ``render_mode="human"``: on Linux an X11 or Wayland
    display named in the environment (``DISPLAY``, ``WAYLAND_DISPLAY``); elsewhere assumed.
    Without one, MuJoCo's viewer cannot initialize GLFW and ends the process (no exception)."""
    if not sys.platform.startswith("linux"):
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def render_modes() -> list[str]:
    """The env's ``metadata["render_modes"]``: ``rgb_array`` (offscreen), and ``human`` where
    :func:`has_display` — so that gymnasium's ``check_env``, which renders every declared mode,
    does not end a headless process."""
    return ["human", "rgb_array"] if has_display() else ["rgb_array"]


def check_render_options(render_mode: object, modes: Sequence[str], camera_name: object) -> None:
    """The render mode (None or one of ``modes``) and the camera (``track`` or ``side``)."""
    if render_mode == "human" and "human" not in modes:
        raise ValueError(
            "render_mode: 'human' needs a display (DISPLAY and WAYLAND_DISPLAY are unset); headless, "
            "use render_mode='rgb_array' with MUJOCO_GL=egl or osmesa"
        )
    if render_mode is not None and render_mode not in modes:
        raise ValueError(f"render_mode: must be one of {list(modes)}, got {render_mode!r}")
    if camera_name not in (names.TRACKING_CAMERA, names.SIDE_CAMERA):
        raise ValueError(f"camera_name: must be {names.TRACKING_CAMERA!r} or {names.SIDE_CAMERA!r}")


def render_size(width: object, height: object) -> tuple[int, int]:
    """(width, height) [px], each an integer in [1, 8192]."""
    for name, value in (("width", width), ("height", height)):
        if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= 8192:
            raise ValueError(f"{name}: must be an integer in [1, 8192] pixels, got {value!r}")
    return int(width), int(height)  # type: ignore[call-overload]


def offscreen_renderer(model: Any, width: int, height: int) -> Any:
    """``mujoco.Renderer`` of ``width`` × ``height``; a ``RuntimeError`` saying which GL backend
    failed and how to choose one when it cannot be made."""
    import mujoco

    model.vis.global_.offwidth = max(model.vis.global_.offwidth, width)
    model.vis.global_.offheight = max(model.vis.global_.offheight, height)
    try:
        return mujoco.Renderer(model, height=height, width=width)
    except Exception as exc:
        backend = os.environ.get("MUJOCO_GL", "(unset: the platform's default)")
        raise RuntimeError(
            f"cannot render offscreen with MUJOCO_GL={backend}: {type(exc).__name__}: {exc}; headless "
            "machines need MUJOCO_GL=egl (Debian: libegl1) or MUJOCO_GL=osmesa (libosmesa6), set before "
            "mujoco is imported"
        ) from None


class SceneView:
    """An env's view of its scene: ``rgb_array`` frames of ``width`` × ``height`` from
    ``camera`` (:func:`offscreen_renderer`), or MuJoCo's passive viewer for ``human``; made on
    first use, closed by :meth:`close`."""

    def __init__(self, mode: str | None, width: int, height: int, camera: str) -> None:
        self.mode, self.width, self.height, self.camera = mode, width, height, camera
        self._renderer: Any = None

    def render(self, model: Any, data: Any) -> Any:
        """The frame of ``data`` (its derived quantities current), or None for ``human``."""
        if self.mode == "human":
            if self._renderer is None:
                from mujoco import viewer

                self._renderer = viewer.launch_passive(model, data)
            self._renderer.sync()
            return None
        if self._renderer is None:
            self._renderer = offscreen_renderer(model, self.width, self.height)
        self._renderer.update_scene(data, camera=self.camera)
        return self._renderer.render()

    def close(self) -> None:
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
