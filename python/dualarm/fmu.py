"""FMI 2.0 co-simulation FMUs of a scenario (`Scenario.to_fmu`, `dualarm export fmu`).

An FMU is a zip archive: `modelDescription.xml` (written by the core from the same variable list
its binary serves), `binaries/linux64/<modelIdentifier>.so` (the FMU library the package ships,
the Rust environment and controllers behind the FMI 2.0 C API: no Python where it runs) and
`resources/` (`scenario.toml`, the resolved scenario; `fmu.toml`, which FMU it is). docs/fmi.md
lists the variables and how to use the FMUs.
"""

from __future__ import annotations

import re
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

#: The FMU library's file name beside the package's modules.
LIBRARY_NAME = "dualarm_fmi.so"

#: The FMI platform folder of the one platform built.
PLATFORM = "linux64"


def library() -> Path:
    """The FMU library this install ships; a `FileNotFoundError` saying how to build it when it
    has none (an editable install: `pip install .`'s wheel carries it, scripts/build_backend.py)."""
    path = Path(__file__).with_name(LIBRARY_NAME)
    if not path.is_file():
        raise FileNotFoundError(
            f"this install of dualarm has no FMU library ({path}): `pip install .` puts it there; "
            "from a source checkout run `cargo build --release --locked -p dualarm-fmi` and copy "
            f"target/release/libdualarm_fmi.so to {path}"
        )
    return path


def write(
    path: Path | str,
    model_identifier: str,
    model_description: str,
    fmu_toml: str,
    scenario_toml: str,
) -> Path:
    """Writes the FMU archive at `path` (the parts as the core gives them); returns the path."""
    binary = library().read_bytes()
    path = Path(path)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("modelDescription.xml", model_description)
        z.writestr(f"binaries/{PLATFORM}/{model_identifier}.so", binary)
        z.writestr("resources/fmu.toml", fmu_toml)
        z.writestr("resources/scenario.toml", scenario_toml)
    return path


def model_description(fmu: Path | str) -> ET.Element:
    """The parsed `modelDescription.xml` of an FMU archive."""
    with zipfile.ZipFile(fmu) as z:
        return ET.fromstring(z.read("modelDescription.xml"))


_ARM_JOINT = re.compile(r"arm(\d)(\.J(\d))?")


def _pattern(text: str) -> str:
    """A name or description with its arm and joint numbers as {i} and {j}."""
    text = _ARM_JOINT.sub(lambda m: "arm{i}" + (".J{j}" if m.group(2) else ""), text)
    text = re.sub(r"\b([Aa]rm) \d", r"\1 {i}", text)
    text = re.sub(r"\bjoint \d", "joint {j}", text)
    return re.sub(r"\{T\d\}", "{Ti}", text)


def variable_table(fmu: Path | str) -> str:
    """The FMU's variables as a Markdown table, in value-reference order, the arms' and joints'
    repeats as one row (`arm{i}.J{j}.angle`, i = 1, 2, j = 1..7) with every unit and description
    they take."""
    rows: dict[tuple[str, str], dict] = {}
    for v in model_description(fmu).iter("ScalarVariable"):
        causality = v.get("causality", "")
        if causality == "independent":
            continue
        real = v.find("Real")
        unit = real.get("unit", "") if real is not None else ""
        start = real.get("start", "") if real is not None and causality == "parameter" else ""
        row = rows.setdefault(
            (_pattern(v.get("name", "")), causality),
            {"units": [], "descriptions": [], "count": 0, "start": start},
        )
        for key, value in [("units", unit), ("descriptions", _pattern(v.get("description", "")))]:
            if value not in row[key]:
                row[key].append(value)
        row["count"] += 1
    lines = [
        "| variable | causality | unit | count | start | description |",
        "|---|---|---|---|---|---|",
    ]
    for (name, causality), row in rows.items():
        units, what = " or ".join(row["units"]), "; or ".join(row["descriptions"])
        lines.append(
            f"| `{name}` | {causality} | {units} | {row['count']} | {row['start']} | {what} |"
        )
    return "\n".join(lines) + "\n"


def documentation_tables(folder: Path) -> str:
    """The variable tables docs/fmi.md shows: paper's plant FMU and each controller's, written
    into `folder`."""
    from dualarm import Scenario

    scenario = Scenario.load("paper")
    parts = []
    for controller in [None, "cmc", "pc", "pc-adaptive"]:
        title = "The plant FMU" if controller is None else f"The controller FMU `{controller}`"
        fmu = scenario.to_fmu(folder / f"{controller or 'plant'}.fmu", controller)
        parts.append(f"### {title}\n\n{variable_table(fmu)}")
    return "\n".join(parts)


def main() -> None:
    """Prints the tables of docs/fmi.md (`python -m dualarm.fmu`)."""
    import tempfile

    with tempfile.TemporaryDirectory() as folder:
        print(documentation_tables(Path(folder)), end="")


if __name__ == "__main__":
    main()
