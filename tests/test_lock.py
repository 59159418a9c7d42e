"""environment.lock pins every installed package with ==."""

import re
from importlib import metadata

from roughnav.paths import LOCK_FILE


def lock_pins():
    pins = {}
    for line in LOCK_FILE.read_text().splitlines():
        line = line.split("#", 1)[0].strip()
        if not line or line.startswith("-"):
            continue
        match = re.fullmatch(r"([A-Za-z0-9_.\-]+)==(\S+)", line)
        assert match, f"unpinned line in environment.lock: {line!r}"
        pins[re.sub(r"[-_.]+", "-", match[1]).lower()] = match[2]
    return pins


def test_every_installed_package_is_pinned_in_the_lock():
    pins = lock_pins()
    assert pins["torch"].startswith("2.13.0")
    missing, mismatched = [], []
    for dist in metadata.distributions():
        name = re.sub(r"[-_.]+", "-", dist.metadata["Name"]).lower()
        if name == "roughnav":
            continue
        if name not in pins:
            missing.append(name)
        elif pins[name] != dist.version:
            mismatched.append((name, pins[name], dist.version))
    assert not missing, f"installed but not in environment.lock: {missing}"
    assert not mismatched, f"installed version differs from the lock: {mismatched}"
