"""``bikesim compare``: the regression report of either bicycle, both contact modes."""

from __future__ import annotations

import argparse
import sys
import threading
import time

from bikesim.cli.args import NamedParameters, add_command, add_mode_option
from bikesim.cli.output import CommandResult, dumps, json_value, render_table, value_label
from bikesim.sim.modes import MODES

PROG = "bikesim"


def add_parsers(commands: argparse._SubParsersAction) -> None:
    """Register ``compare``."""
    compare = add_command(
        commands,
        "compare",
        "The regression report: the MuJoCo model against the nonlinear reference (eigenvalues, "
        "critical speeds, trajectories, steady turns; for the unmanned bicycle the mechanism on a "
        "welded frame, the whole bicycle with the platform held and driven, static balance), each "
        "quantity with its tolerance; exit status 1 when a tolerance is exceeded.",
        _cmd_compare,
        unmanned=True,
    )
    add_mode_option(
        compare,
        "MuJoCo contact mode: fast (soft contacts) or exact (knife-edge constraints); "
        "default both, one after the other",
    )


class Heartbeat:
    """Stage messages on stderr, and every ``every`` s within a long stage a line saying it is
    still running (the unmanned bicycle's reference rides take tens of seconds each)."""

    def __init__(self, every: float = 10.0) -> None:
        self.every, self._stage, self._started = every, "", 0.0
        self._timer: threading.Timer | None = None

    def stage(self, text: str) -> None:
        self.stop()
        self._stage, self._started = text, time.monotonic()
        print(f"{PROG} compare: {text}", file=sys.stderr, flush=True)
        self._arm()

    def _arm(self) -> None:
        self._timer = threading.Timer(self.every, self._beat)
        self._timer.daemon = True
        self._timer.start()

    def _beat(self) -> None:
        elapsed = time.monotonic() - self._started
        print(f"{PROG} compare: {self._stage} (still running, {elapsed:.0f} s)", file=sys.stderr, flush=True)
        self._arm()

    def stop(self) -> None:
        if self._timer is not None:
            self._timer.cancel()
            self._timer = None


def _cmd_compare(args: argparse.Namespace) -> CommandResult:
    from bikesim.validation.regression import regression_report  # imports mujoco: only when needed
    from bikesim.validation.unmanned import unmanned_regression_report

    named: NamedParameters = args.params
    modes: tuple[str, ...] = (args.mode,) if args.mode else MODES
    report: list[tuple[str, list[dict[str, object]]]] = []
    heartbeat = Heartbeat()
    for mode in modes:

        def progress(message: str, mode: str = mode) -> None:  # on stderr, JSON mode included
            heartbeat.stage(f"{mode} mode: {message}")

        try:
            if named.mechanism is None:
                computed = regression_report(named.params, mode, progress=progress)
            else:
                computed = unmanned_regression_report(named.params, named.mechanism, mode, progress=progress)
        finally:
            heartbeat.stop()
        report.append(
            (
                mode,
                [{"mode": mode, **{k: json_value(v) for k, v in row.as_dict().items()}} for row in computed],
            )
        )
    all_rows = [row for _, rows in report for row in rows]
    passed = sum(1 for row in all_rows if row["pass"])
    ok = passed == len(all_rows)
    failed = f"{len(all_rows) - passed} of {len(all_rows)} regression quantities exceed their tolerance"
    if args.json:
        return CommandResult(dumps({"rows": all_rows, "passed": ok}), 0 if ok else 1)
    model = "the unmanned bicycle's MuJoCo model" if named.mechanism else "the MuJoCo model"
    out = [
        f"Regression: {model} against the nonlinear reference; parameters {named.spec}",
        "error: absolute for lean and steer angles [rad], relative otherwise; trajectory rows: the "
        "largest error over the run, MuJoCo and reference at its end",
    ]
    for mode, rows in report:
        table = [["quantity", "MuJoCo", "reference", "error", "tolerance", "pass"]]
        for row in rows:
            table.append(
                [
                    str(row["quantity"]),
                    value_label(row["mujoco"]),
                    value_label(row["reference"]),
                    "-" if row["error"] is None else f"{row['error']:.2e}",
                    f"{row['tolerance']:.1e}",
                    "yes" if row["pass"] else "FAIL",
                ]
            )
        contacts = "soft contacts" if mode == "fast" else "knife-edge constraints"
        out += [
            "",
            f"MuJoCo {mode} mode ({contacts})",
            render_table(table, right=[False, True, True, True, True, False]),
        ]
    out += ["", f"{passed} of {len(all_rows)} passed"]
    return CommandResult("\n".join(out) + "\n", 0 if ok else 1, None if ok else failed)
