"""Remove Fast DDS shared-memory files that no live process holds (left behind by killed runs)."""
from __future__ import annotations

import os
from pathlib import Path

SHM = Path("/dev/shm")


def _held() -> set[str]:
    held: set[str] = set()
    for proc in Path("/proc").iterdir():
        if not proc.name.isdigit():
            continue
        try:
            held.update(line.split(None, 5)[-1].strip() for line in (proc / "maps").read_text().splitlines()
                        if "/dev/shm/" in line)
            for fd in (proc / "fd").iterdir():
                target = os.readlink(fd)
                if target.startswith("/dev/shm/"):
                    held.add(target)
        except OSError:
            continue
    return held


def clean_stale_segments() -> int:
    """Delete unheld ``fastrtps_*`` segments and ports in /dev/shm; returns how many were removed."""
    if not SHM.is_dir():
        return 0
    held = _held()
    removed = 0
    for path in SHM.iterdir():
        if ("fastrtps" in path.name or "fast_datasharing" in path.name) and str(path) not in held:
            try:
                path.unlink()
                removed += 1
            except OSError:
                pass
    return removed
