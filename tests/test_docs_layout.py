"""docs/architecture.md's crate table says what the manifests say: every crate of the workspace has
a row, and each row's workspace imports are exactly the `dualarm-*` entries of that crate's
`[dependencies]`. The README links to that table instead of keeping a copy."""

import re
import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
ARCHITECTURE = ROOT / "docs" / "architecture.md"


def _rows() -> dict[str, set[str]]:
    """folder -> the workspace crates its row says it imports (short names, "—" for none)."""
    rows = {}
    for line in ARCHITECTURE.read_text().splitlines():
        m = re.match(
            r"\| `((?:crates/[\w-]+)|benches)` \| `[\w.-]+` \| .*? \| (.*?) \| .*? \|$", line
        )
        if m:
            imports = m.group(2).strip()
            rows[m.group(1)] = set() if imports == "—" else {s.strip() for s in imports.split(",")}
    return rows


def _manifest_imports(folder: str) -> set[str]:
    manifest = tomllib.loads((ROOT / folder / "Cargo.toml").read_text())
    return {
        name.removeprefix("dualarm-")
        for name in manifest.get("dependencies", {})
        if name.startswith("dualarm-")
    }


def test_every_workspace_crate_has_a_row_with_its_manifest_imports():
    members = tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["members"]
    rows = _rows()
    assert set(rows) == set(members), "docs/architecture.md's crate table against the workspace"
    for folder in members:
        assert rows[folder] == _manifest_imports(folder), folder


def test_the_readme_links_to_the_crate_table_and_keeps_no_copy():
    readme = (ROOT / "README.md").read_text()
    assert "docs/architecture.md#the-crates" in readme
    assert "imports:" not in readme and "dualarm-plant-rapier" not in readme
