"""Where numba keeps the services' compiled kernels: one folder per version of their source.

numba's cache (`cache=True`) notices a change only to the file that defines a kernel,
not to a helper it inlines or calls from another file (numba's documented limitation):
after an edit or an update to, say, time/shared_sweeps.py, time/lusgs.py's kernels
would run their old machine code. So the kernels are cached under a folder named by a
hash of every Python source of the services and of numba's version: any change
compiles afresh, and an unchanged tree reuses what it compiled. The folder lies under
$NUMBA_CACHE_DIR when set (docker compose's volume), else under
$XDG_CACHE_HOME/jettison/numba or ~/.cache/jettison/numba; where none can be written,
numba's own choice (beside the sources) stands.

`select_kernel_cache` runs when jettison.services is imported, before any kernel is
decorated (numba picks a kernel's cache folder then); it sets the environment, which
numba reads when it is first imported, so that importing the registry costs no numba.
"""

from __future__ import annotations

import hashlib
import os
import sys
from importlib.metadata import version
from pathlib import Path

SERVICES = Path(__file__).resolve().parent
KEY_LENGTH = 16


def source_key(root: Path | str = SERVICES) -> str:
    """Hash of numba's version and every .py under root (paths and contents)."""
    root = Path(root)
    digest = hashlib.sha256(version("numba").encode())
    for path in sorted(root.rglob("*.py")):
        digest.update(path.relative_to(root).as_posix().encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()[:KEY_LENGTH]


def kernel_cache_folder(key: str, environ=os.environ) -> Path:
    """The folder for kernels of source `key`. A NUMBA_CACHE_DIR that already ends in
    the key (set so by a parent process) is kept as it is."""
    given = environ.get("NUMBA_CACHE_DIR")
    if given:
        base = Path(given)
        return base if base.name == key else base / key
    cache_home = environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(cache_home) / "jettison" / "numba" / key


def select_kernel_cache(root: Path | str = SERVICES) -> Path | None:
    """Point numba's cache (and child processes') at kernel_cache_folder; None where the
    folder cannot be made (numba's default then stands)."""
    folder = kernel_cache_folder(source_key(root))
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError:
        return None
    os.environ["NUMBA_CACHE_DIR"] = str(folder)
    if "numba" in sys.modules:  # imported already (by a caller of ours): tell its config too
        sys.modules["numba"].config.CACHE_DIR = str(folder)
    return folder
