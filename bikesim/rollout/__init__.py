"""Batches of episodes of a bikesim environment, recorded to an ``.npz`` file with a JSON sidecar.

:func:`write_rollouts` (the ``bikesim rollout`` command) runs N episodes of at most T
control steps of ``bikesim/Bicycle-v0`` (or another id registered with a
:class:`bikesim.envs.bicycle.BicycleEnv` entry point) under a policy, and writes

* ``PATH`` (``.npz``, compressed) — the arrays below;
* ``PATH.with_suffix(".json")`` — the sidecar: versions of bikesim, MuJoCo, gymnasium,
  NumPy and Python, the env id, the keyword arguments given to ``gymnasium.make`` and
  the resolved settings (mode, task, target speed, timestep, frame skip, control step,
  step limit), the parameter set (``WhippleParameters.to_dict()``; for the unmanned bicycle
  also its ``mechanism``, else null), the policy, seed,
  episodes, steps, which episodes ran on which path, every array's shape, dtype, unit
  and meaning, and the creation time (UTC, ISO 8601);
* optionally an ``.mp4`` of episode 0 (``video=``).

Every file is written to a temporary file in its own directory and moved into place with
``os.replace`` only after the whole run has succeeded, so an interrupted or failed run
leaves no partial file (and keeps any older file of the same name intact).

File format
-----------
N = episodes, T = steps, ``obs_dim`` = 9, ``nu`` = 2 (``bikesim/UnmannedBicycle-v1``:
13 and 3, or 6 with raw efforts; the sidecar's ``observation_units`` name them).
Episode ``i`` is reset with seed
``seed + i``.  ``lengths[i]`` is the number of control steps it actually ran (≤ T; fewer
when it terminated, or when the env's ``TimeLimit`` truncated it); every float array is
NaN after the end (``times``/``observations`` from index ``lengths[i] + 1``, the others
from ``lengths[i]``).  Index 0 of ``times`` and ``observations`` is the reset; index k+1
follows action k.

=========================  ==================  ========================================================
array                      shape               unit
=========================  ==================  ========================================================
``times``                  (N, T+1)            s (simulation time)
``observations``           (N, T+1, obs_dim)   rad, rad, rad/s, rad/s, m/s, m/s, rad/s, rad, m
                                               (:data:`bikesim.envs.bicycle.OBSERVATION`)
``actions``                (N, T, nu)          N m: [pedal, steer] as given to ``env.step``
                                               (the env clips them to the action space)
``rewards``                (N, T)              1 (dimensionless)
``lengths``                (N,)                steps (int64)
``terminated``             (N,)                bool: fell (or diverged) at the last step
``truncated``              (N,)                bool: the env's ``TimeLimit`` ended it; reaching T
                                               alone sets neither flag
``info_lean``              (N, T)              rad
``info_steer``             (N, T)              rad
``info_speed``             (N, T)              m/s
``info_heading_error``     (N, T)              rad
``info_slip``              (N, T)              m/s (largest tyre slip speed)
``info_energy``            (N, T)              J (kinetic + potential)
``info_diverged``          (N, T)              1 (0.0 or 1.0; NaN padded)
``info_time``              (N, T)              s (equal to ``times[:, 1:]``)
``info_reward_<term>``     (N, T)              1, for each term of :mod:`bikesim.envs.tasks`: alive, lean,
                                               speed, heading, progress, effort
=========================  ==================  ========================================================

Policies
--------
``zero``
    No torque.
``random``
    Uniform samples of the action space, seeded with ``seed + i`` for episode i
    (``env.action_space.seed(seed + i)``, then one ``sample()`` per step).
``lqr``
    :class:`bikesim.control.BicyclePolicy` (LQR balance, heading loop and speed PI),
    built as ``BicyclePolicy(params, task)`` and ``reset()`` at each episode start.
a path to an ``.npz`` file
    Open-loop actions: the file's ``actions`` array, shape (T_file, nu) with
    T_file ≥ T, finite, in N m; row k is applied at step k of every episode
    (rows past T are ignored).
a path to a trained policy's ``.zip``
    :func:`load_policy` (:mod:`bikesim.rollout.trained`, the ``rl`` extra): the model and the
    observation normalization of its ``.json``, closed-loop on the raw observations; its
    sizes must match the env's (the CLI runs it in the env it was trained in).

Batched path
------------
The open-loop policies (``zero``, ``random``, a file) run in chunks that stop with the episode
(:mod:`bikesim.rollout.batched`).  Each episode is reset once (``env.reset(seed=seed + i)``)
and its actions are planned for the whole episode (the random policy's in one draw, the same
numbers as ``sample()`` step by step).  Two lanes — the run's env and a copy made from its
spec — each take the next episode as they finish one, each driven by its own thread; the
physics releases the GIL, so one lane's physics runs while the other's Python does.

* **Exact mode** (the envs' default): the lane rolls its env's own ``MjData`` in C, 64
  control steps per call (:meth:`bikesim.sim.Simulation.roll`, ``motion.c``): each step's
  control, its ``frame_skip`` physics steps and its motion row, exactly as ``env.step``
  computes them, stopping after a step that falls (so a chunk costs no physics past a fall)
  or diverges.  The observations, rewards, terminations and info of a whole chunk then come
  at once from its rows (:meth:`~bikesim.envs.bicycle.BicycleEnv.outcomes`,
  :mod:`bikesim.envs.outcome`), the task advanced over the chunk as step by step.
* **Fast mode** (no native rows): the lane rolls the physics on :func:`mujoco.rollout` in
  chunks of 8 control steps, from the FULLPHYSICS state and warm start the reset produced;
  each control step's state is put back into the env's ``MjData`` (``mj_setState``,
  ``mj_forward``) and its outcome computed by :meth:`~bikesim.envs.bicycle.BicycleEnv.outcome`,
  the code ``env.step`` runs.

Either way the arrays are bit-identical to the stepping loop's (``tests/rollout/test_rollout.py``
checks both envs, every task, moving targets and falls included, byte for byte).  An episode
that diverges before it ends (a MuJoCo warning, a non-finite state, a failure of the native
callback; on ``mujoco.rollout``, which freezes a trajectory at its first warning, a frozen state)
is run again with the stepping loop (the JSON lists it under ``stepped_episodes``), so a
divergence is reported exactly as ``env.step`` reports it.  ``batch=False`` (``--no-batch``)
forces the stepping loop for every episode.  Its speed against the stepping loop:
``docs/benchmarks.md`` ("Rollouts").
"""

from bikesim.rollout.errors import RolloutError, RolloutInputError
from bikesim.rollout.files import write_rollouts
from bikesim.rollout.policies import POLICIES, load_action_file
from bikesim.rollout.recorder import ARRAY_UNITS, INFO_UNITS
from bikesim.rollout.run import DEFAULT_ENV, FORMAT, RolloutResult, run_rollouts
from bikesim.rollout.trained import TrainedPolicy, load_policy

__all__ = [
    "ARRAY_UNITS",
    "DEFAULT_ENV",
    "FORMAT",
    "INFO_UNITS",
    "POLICIES",
    "RolloutError",
    "RolloutInputError",
    "RolloutResult",
    "TrainedPolicy",
    "load_action_file",
    "load_policy",
    "run_rollouts",
    "write_rollouts",
]
