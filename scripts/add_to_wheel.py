"""Adds a library to a wheel: `add_to_wheel.py WHEEL LIBRARY MODULE` stores LIBRARY as
dualarm/MODULE<the interpreter's extension suffix> (a second build of the core), or as
dualarm/MODULE when MODULE ends in `.so` (a library that is not a Python module: the FMUs'
binary), and lists it in the wheel's RECORD (path, sha256, size), as the wheel format asks of every
file."""

import base64
import hashlib
import sys
import sysconfig
import zipfile
from pathlib import Path


def record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def main() -> None:
    wheel, library, module = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
    suffix = "" if module.endswith(".so") else sysconfig.get_config_var("EXT_SUFFIX")
    name = f"dualarm/{module}{suffix}"
    data = library.read_bytes()
    rebuilt = wheel.with_suffix(".tmp")
    with zipfile.ZipFile(wheel) as src, zipfile.ZipFile(rebuilt, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            content = src.read(item)
            if item.filename.endswith(".dist-info/RECORD"):
                lines = [
                    line
                    for line in content.decode().splitlines()
                    if line and not line.startswith(f"{name},")
                ]
                lines.insert(len(lines) - 1, record_line(name, data))
                content = ("\n".join(lines) + "\n").encode()
            elif item.filename == name:
                continue
            dst.writestr(item, content)
        info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
        info.external_attr = 0o755 << 16
        info.compress_type = zipfile.ZIP_DEFLATED
        dst.writestr(info, data)
    rebuilt.replace(wheel)
    print(f"added {name} ({len(data) / 1e6:.1f} MB) to {wheel.name}")


if __name__ == "__main__":
    main()
