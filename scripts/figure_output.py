"""What the figure scripts share: their command line (--out, --force) and the write-out of a
figure with its JSON summary beside it, each file written whole or not at all."""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any

from dualarm.files import write_new


def arguments(doc: str) -> argparse.Namespace:
    """--out (a folder) and --force (overwrite), with the script's docstring's first line."""
    parser = argparse.ArgumentParser(description=doc.splitlines()[0])
    parser.add_argument("--out", type=Path, required=True)
    parser.add_argument("--force", action="store_true", help="overwrite existing files")
    return parser.parse_args()


def write_figure(out: Path, stem: str, fig: Any, summary: dict, force: bool) -> None:
    """`fig` as out/stem.png and `summary` as out/stem.json, which is printed too."""
    text = json.dumps(summary, indent=2) + "\n"
    write_new(out / f"{stem}.png", lambda p: fig.savefig(p, dpi=110), force)
    write_new(out / f"{stem}.json", lambda p: p.write_text(text), force)
    print(text, end="")
