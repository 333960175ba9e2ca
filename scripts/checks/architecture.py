"""The package's architecture, read off its source: layers, the import rules, the import graph.

    python scripts/checks/architecture.py            # check the rules, draw the figure, rewrite the table
    python scripts/checks/architecture.py --check    # exit 1 if an import breaks a rule or closes a circle

The layers and the rules below are the one statement of the architecture: the test
``tests/test_architecture.py`` checks every import of the package against them,
``docs/figures/architecture.png`` draws them with the imports found in the source, and
``docs/architecture.md`` gets the rules table (between its ``rules-table`` markers) and the
module table (between ``module-table``: every module with the first line of its docstring).
Imports are read from the syntax tree (every ``import`` and ``from … import``, at module
level, inside functions and under ``TYPE_CHECKING`` alike), so nothing is imported to draw
the graph.
"""

from __future__ import annotations

import argparse
import ast
import re
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PACKAGE = ROOT / "bikesim"
DOC = ROOT / "docs" / "architecture.md"
FIGURE = ROOT / "docs" / "figures" / "architecture.png"
#: The generated parts of the document: (start marker, end marker).
MODULE_TABLE = ("<!-- module-table:start -->", "<!-- module-table:end -->")
RULES_TABLE = ("<!-- rules-table:start -->", "<!-- rules-table:end -->")


@dataclass(frozen=True)
class Layer:
    name: str
    prefixes: tuple[str, ...]
    """Modules of this layer: these names and everything under them."""
    may_import: tuple[str, ...]
    """The layers below it that it may import (its own always)."""
    role: str


#: From the bottom up.  A module belongs to the layer of its longest matching prefix.
LAYERS = (
    Layer(
        "parameters",
        (
            "bikesim.parameters",
            "bikesim.inputfiles",
            "bikesim.conventions",
            "bikesim.states",
            "bikesim._lazy",
            "bikesim.native",
        ),
        (),
        "the 26 symbols, frames and signs, initial states, measured sets, Chen's vehicle, the native build",
    ),
    Layer(
        "mechanism", ("bikesim.mechanism",), ("parameters",), "the tilt mechanism's parameters, kinematics"
    ),
    Layer("reference", ("bikesim.reference",), ("parameters", "mechanism"), "analytic models; never mujoco"),
    Layer("model", ("bikesim.model",), ("parameters", "mechanism"), "parameters → MjSpec → MJCF"),
    Layer(
        "sim", ("bikesim.sim",), ("parameters", "mechanism", "model"), "MuJoCo stepping, both contact modes"
    ),
    Layer(
        "task spec",
        (
            "bikesim.envs.observations",
            "bikesim.envs.tasks",
            "bikesim.envs.registration",
            "bikesim.envs.defaults",
            "bikesim.envs.scenarios",
            "bikesim.envs.disturbances",
            "bikesim.envs.speed_loop",
        ),
        ("parameters",),
        "observations, tasks, rewards, env ids and defaults, scenarios, disturbances",
    ),
    Layer(
        "envs",
        ("bikesim.envs",),
        ("parameters", "mechanism", "reference", "model", "sim", "task spec"),
        "gymnasium environments",
    ),
    Layer(
        "batched",
        ("bikesim.mjx",),
        ("parameters", "model", "sim", "task spec", "envs"),
        "the envs on MJX, JAX arrays",
    ),
    Layer(
        "control",
        ("bikesim.control",),
        ("parameters", "mechanism", "reference", "model", "sim", "task spec"),
        "controllers designed on the reference",
    ),
    Layer(
        "validation",
        ("bikesim.validation",),
        ("parameters", "mechanism", "reference", "model", "sim", "control"),
        "where simulation and reference meet",
    ),
    Layer(
        "rollout",
        ("bikesim.rollout",),
        ("parameters", "model", "sim", "task spec", "envs", "control"),
        "recorded episodes",
    ),
    Layer(
        "vehicles",
        ("bikesim.vehicles",),
        ("parameters", "reference", "model", "sim"),
        "the steering study's vehicles",
    ),
    Layer(
        "cli",
        ("bikesim.cli", "bikesim.__main__"),
        (
            "parameters",
            "mechanism",
            "reference",
            "model",
            "sim",
            "task spec",
            "envs",
            "control",
            "validation",
            "rollout",
            "vehicles",
        ),
        "the bikesim command",
    ),
    Layer("package", ("bikesim",), ("parameters", "task spec"), "the package namespace"),
)
#: Every layer may read the version from the package namespace.
ANYONE_MAY_IMPORT = ("bikesim",)


def layer_of(module: str) -> Layer:
    """The layer of a module (``bikesim.x.y``) by its longest matching prefix."""
    best: tuple[int, Layer] | None = None
    for layer in LAYERS:
        for prefix in layer.prefixes:
            if module == prefix or module.startswith(prefix + "."):
                if best is None or len(prefix) > best[0]:
                    best = (len(prefix), layer)
    if best is None:
        raise LookupError(f"{module}: in no layer")
    return best[1]


def module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def modules() -> dict[str, Path]:
    """Every module of the package: name → file."""
    return {module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def imports_of(path: Path, name: str) -> set[str]:
    """The bikesim modules that ``path`` (module ``name``) imports, resolved to modules."""
    known = modules()
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        targets: Iterable[str] = ()
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                base = ".".join([*anchor, *filter(None, [base])])
            # ``from pkg import sub`` imports the submodule when there is one.
            targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in known else base for a in node.names]
        for target in targets:
            while target and target not in known:
                target = target.rpartition(".")[0]
            if target.startswith("bikesim"):
                found.add(target)
    found.discard(name)
    return found


def import_graph() -> dict[str, set[str]]:
    return {name: imports_of(path, name) for name, path in modules().items()}


def violations(graph: dict[str, set[str]] | None = None) -> list[str]:
    """Every import that breaks a rule, as 'importer -> imported (layer -> layer)'."""
    graph = import_graph() if graph is None else graph
    broken = []
    for importer, targets in sorted(graph.items()):
        source = layer_of(importer)
        for target in sorted(targets):
            destination = layer_of(target)
            if destination == source or target in ANYONE_MAY_IMPORT:
                continue
            if destination.name not in source.may_import:
                broken.append(f"{importer} -> {target} ({source.name} -> {destination.name})")
    return broken


def circles(graph: dict[str, set[str]] | None = None) -> list[list[str]]:
    """The import circles: every set of two or more modules that import one another, directly
    or around (the strongly connected components of the graph), each sorted."""
    graph = import_graph() if graph is None else graph

    def reach(start: str) -> set[str]:
        seen, todo = set(), [start]
        while todo:
            for target in graph.get(todo.pop(), ()):
                if target not in seen:
                    seen.add(target)
                    todo.append(target)
        return seen

    reachable = {name: reach(name) for name in graph}
    found: list[list[str]] = []
    placed: set[str] = set()
    for name in sorted(graph):
        if name in placed or name not in reachable[name]:
            continue
        members = sorted(m for m in reachable[name] if name in reachable[m])
        placed.update(members)
        found.append(members)
    return found


def first_docstring_line(path: Path) -> str:
    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    line = " ".join(doc.split("\n\n")[0].split())
    line = re.sub(r":\w+:`~?([^`]+)`", r"`\1`", line).replace("``", "`")  # reST roles -> Markdown code
    return line.replace("|", "\\|")


def module_table() -> str:
    rows = ["| layer | module | what |", "|---|---|---|"]
    order = {layer.name: i for i, layer in enumerate(LAYERS)}
    files = modules()
    for name in sorted(files, key=lambda n: (order[layer_of(n).name], n)):
        path = files[name].relative_to(ROOT).as_posix()
        rows.append(
            f"| {layer_of(name).name} | [`{name}`](../{path}) | {first_docstring_line(files[name])} |"
        )
    return "\n".join(rows) + "\n"


def rules_table() -> str:
    rows = ["| layer | its modules | may import |", "|---|---|---|"]
    for layer in LAYERS:
        mods = ", ".join(f"`{p}`" for p in layer.prefixes)
        rows.append(f"| {layer.name} | {mods} | {', '.join(layer.may_import) or '—'} |")
    return "\n".join(rows) + "\n"


def draw(graph: dict[str, set[str]], out: Path) -> None:
    """The layers as rows of boxes (bottom up), with an arrow for every layer-to-layer import."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import FancyBboxPatch

    # Rows from the bottom: layers that do not depend on each other share a row.
    rows = [
        ["parameters"],
        ["mechanism"],
        ["reference", "model"],
        ["sim", "task spec"],
        ["envs", "control", "vehicles"],
        ["validation", "rollout", "batched"],
        ["cli", "package"],
    ]
    assert sorted(n for row in rows for n in row) == sorted(layer.name for layer in LAYERS)
    by_name = {layer.name: layer for layer in LAYERS}
    width, height, gap = 3.8, 0.9, 0.5
    centre: dict[str, tuple[float, float]] = {}
    for r, row in enumerate(rows):
        total = len(row) * width + (len(row) - 1) * gap
        for c, name in enumerate(row):
            centre[name] = (-total / 2 + width / 2 + c * (width + gap), r * 1.7)
    edges: dict[tuple[str, str], int] = {}
    for importer, targets in graph.items():
        a = layer_of(importer).name
        for target in targets:
            b = layer_of(target).name
            if a != b and target not in ANYONE_MAY_IMPORT:
                edges[(a, b)] = edges.get((a, b), 0) + 1
    fig, ax = plt.subplots(figsize=(12, 9.5))
    reference_like = {"reference", "mechanism", "parameters", "task spec"}
    for name, (x, y) in centre.items():
        colour = "#dbe9f6" if name in reference_like else "#fbe3d6"
        ax.add_patch(
            FancyBboxPatch(
                (x - width / 2, y - height / 2),
                width,
                height,
                boxstyle="round,pad=0.02,rounding_size=0.12",
                fc=colour,
                ec="#333333",
                lw=1.2,
                zorder=2,
            )
        )
        ax.text(x, y + 0.14, name, ha="center", va="center", fontsize=12, weight="bold", zorder=3)
        ax.text(x, y - 0.2, by_name[name].role, ha="center", va="center", fontsize=7, zorder=3)
    for (a, b), count in sorted(edges.items()):
        (x0, y0), (x1, y1) = centre[a], centre[b]
        ax.annotate(
            "",
            xy=(x1, y1 + (height / 2 if y1 < y0 else 0)),
            xytext=(x0, y0 - (height / 2 if y1 < y0 else 0)),
            arrowprops=dict(
                arrowstyle="-|>",
                color="#555555",
                lw=0.4 + 0.25 * min(count, 8),
                alpha=0.6,
                shrinkA=2,
                shrinkB=2,
                connectionstyle="arc3,rad=0.08",
            ),
            zorder=1,
        )
    ax.set_xlim(-8.2, 8.2)
    ax.set_ylim(-0.8, 1.7 * (len(rows) - 1) + 0.8)
    ax.axis("off")
    ax.set_title(
        "bikesim: layers (bottom up) and the imports between them, read from the source\n"
        "blue: no mujoco or gymnasium; arrow width ~ number of module imports",
        fontsize=10,
    )
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110, bbox_inches="tight")
    plt.close(fig)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("--check", action="store_true", help="only check the import rules")
    args = parser.parse_args(argv)
    graph = import_graph()
    broken = violations(graph) + [f"import circle: {' <-> '.join(c)}" for c in circles(graph)]
    for line in broken:
        print(f"rule broken: {line}", file=sys.stderr)
    if args.check:
        return 1 if broken else 0
    draw(graph, FIGURE)
    text = DOC.read_text(encoding="utf-8")
    for (start, end), table in ((RULES_TABLE, rules_table()), (MODULE_TABLE, module_table())):
        head, _, rest = text.partition(start)
        _, _, tail = rest.partition(end)
        text = f"{head}{start}\n{table}{end}{tail}"
    DOC.write_text(text, encoding="utf-8")
    print(f"{len(graph)} modules, {sum(len(t) for t in graph.values())} imports, {len(broken)} broken rules")
    print(f"wrote {FIGURE.relative_to(ROOT)} and the module table of {DOC.relative_to(ROOT)}")
    return 1 if broken else 0


if __name__ == "__main__":
    raise SystemExit(main())
