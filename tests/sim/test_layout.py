"""The native layouts are stated once (``bikesim.sim.layout``): the C sources compile against
the header generated from it, the library reports that header back, and the cache is keyed
on it."""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from bikesim import native
from bikesim.sim import layout
from bikesim.sim.native import build

NATIVE = Path(build.__file__).resolve().parent
SOURCES = {path.name: path.read_text() for path in build.SOURCES}
#: The C names that come from the generated header.
GENERATED = re.compile(r"\b(?:UD|SV|UP|MS|MO)_[A-Z0-9_]+\b|\bROW_[A-Z_]+\b|\bSTATUS_[A-Z_]+\b|\bEMPTY_ROW\b")

needs_cc = pytest.mark.skipif(
    shutil.which("cc") is None and shutil.which("gcc") is None, reason="no C compiler"
)


@pytest.mark.parametrize("name", sorted(SOURCES))
def test_the_c_sources_define_no_layout_of_their_own(name: str) -> None:
    source = SOURCES[name]
    assert f'#include "{layout.HEADER_NAME}"' in source
    defined = re.findall(r"^\s*((?:UD|SV|UP|MS|MO|ROW|STATUS)_[A-Z0-9_]+)\s*=", source, flags=re.M)
    defined += re.findall(r"#define\s+(EMPTY_ROW|UD_\w+|SV_\w+|UP_\w+|MS_\w+|MO_\w+)", source)
    assert defined == []


def test_every_layout_name_the_c_code_reads_is_in_the_generated_header() -> None:
    header = layout.c_header()
    in_header = set(re.findall(r"\b([A-Z][A-Z0-9_]+) =", header)) | set(re.findall(r"#define (\w+)", header))
    used = {name for source in SOURCES.values() for name in GENERATED.findall(source)}
    assert used and used <= in_header, sorted(used - in_header)


def test_the_header_states_the_python_layouts() -> None:
    header = layout.c_header()
    for table in (layout.USERDATA, layout.SERVO, layout.UPRIGHT, layout.MOTION_SPEC, layout.MOTION):
        enum = {
            name.lower(): int(value)
            for name, value in re.findall(rf"\b{table.prefix}_([A-Z0-9_]+) = (\d+)", header)
        }
        assert enum.pop("size") == table.size
        assert enum == {name.lower(): offset for name, offset in table.offsets.items()}
    rows = dict(re.findall(r"\bROW_([A-Z_]+) = (\d+)", header))
    assert {name: int(value) for name, value in rows.items()} == {k.name: k.value for k in layout.RowKind}
    assert f"#define EMPTY_ROW {layout.EMPTY_ROW!r}" in header
    assert f"#define BIKESIM_LAYOUT_HASH {layout.layout_hash()}" in header


@needs_cc
def test_the_library_was_compiled_against_this_header() -> None:
    library = build.native_library()
    function = library.bikesim_layout_hash
    assert function() == layout.layout_hash()


def test_the_cache_key_follows_the_header(monkeypatch: pytest.MonkeyPatch) -> None:
    before = build._target()
    monkeypatch.setattr(build, "c_header", lambda: layout.c_header() + "/* another layout */\n")
    assert build._target() != before


@needs_cc
def test_a_library_of_other_layouts_is_rebuilt(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """A cached library whose digest checks out but whose layouts are not this package's (built
    from an older header) is rebuilt on load."""
    monkeypatch.setenv("BIKESIM_CACHE_DIR", str(tmp_path))
    monkeypatch.delenv("CC", raising=False)
    path = build.library_path()
    source = tmp_path / "old.c"
    source.write_text("int bikesim_layout_hash(void) { return 12345; }\nint bikesim_control;\n")
    cc = shutil.which("cc") or shutil.which("gcc")
    assert cc is not None
    subprocess.run([cc, "-shared", "-fPIC", str(source), "-o", str(path)], check=True)
    native.digest_path(path).write_text(native.sha256(path) + "\n")  # as if built so
    library = build.native_library.__wrapped__()
    assert library.bikesim_layout_hash() == layout.layout_hash()


def test_pack_and_read_name_every_field() -> None:
    values = {name: [float(i)] * size for i, (name, size) in enumerate(layout.UPRIGHT.fields)}
    numbers = layout.UPRIGHT.pack(values)
    assert len(numbers) == layout.UPRIGHT.size
    assert all(layout.UPRIGHT.read(numbers, name) == values[name] for name in values)
    with pytest.raises(
        ValueError, match=r"UP layout: missing \['flat'\], wrong size \['q0'\], unknown \['x'\]"
    ):
        layout.UPRIGHT.pack({**{k: v for k, v in values.items() if k != "flat"}, "q0": [1.0], "x": [0.0]})


@needs_cc
def test_the_knife_edge_numeric_reads_back_as_written() -> None:
    from bikesim.sim import UnmannedSimulation

    sim = UnmannedSimulation(mode="exact")
    c = sim.constraints
    fields = build.read_knife_edge_layout(sim.model.numeric("bikesim_knife_edge").data)
    assert fields.tau == c.tau and fields.unilateral == c.unilateral
    assert fields.wheels == tuple(zip(c.bodies, c.radii, strict=True))
    assert [(a, list(pa), b, list(pb)) for a, pa, b, pb in fields.connects] == [
        (a, list(pa), b, list(pb)) for a, pa, b, pb in c.connects
    ]
    assert fields.limits == tuple(c.limits) and len(fields.limits) == 4
    with pytest.raises(ValueError, match="the layout reads"):
        build.read_knife_edge_layout([*sim.model.numeric("bikesim_knife_edge").data, 0.0])
