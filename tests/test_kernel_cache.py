"""The numba kernel cache is keyed by the services' source (services/kernel_cache.py).

References: numba's documented limitation, reproduced here (a cached kernel keeps the
machine code of a helper from another file after the helper changed), which the keyed
folder must remove; and the key's and the folder's stated properties.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
from pathlib import Path

from jettison.services.kernel_cache import kernel_cache_folder, source_key

HELPER = "from numba import njit\n\n@njit(inline='always')\ndef value():\n    return {}\n"
KERNEL = ("from numba import njit\nfrom helper import value\n\n"
          "@njit(cache=True)\ndef kernel():\n    return value()\n")


def _run_kernel(package: Path, environ: dict, keyed: bool) -> str:
    select = (f"from jettison.services.kernel_cache import select_kernel_cache; "
              f"select_kernel_cache({str(package)!r}); ") if keyed else ""
    code = (f"import sys; sys.path.insert(0, {str(package)!r}); {select}"
            "from kernel import kernel; print(kernel())")
    done = subprocess.run([sys.executable, "-c", code], env=environ, capture_output=True, text=True,
                          timeout=120, check=True)
    return done.stdout.strip()


def _edit_helper(package: Path, value: float) -> None:
    kernel = package / "kernel.py"
    stamp = kernel.stat()
    (package / "helper.py").write_text(HELPER.format(value))
    os.utime(kernel, ns=(stamp.st_atime_ns, stamp.st_mtime_ns))  # the kernel's file untouched


def test_a_changed_helper_is_compiled_afresh(tmp_path):
    for keyed in (False, True):
        package = tmp_path / f"keyed_{keyed}"
        package.mkdir()
        (package / "kernel.py").write_text(KERNEL)
        (package / "helper.py").write_text(HELPER.format(1.0))
        environ = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / f"cache_{keyed}")}
        assert _run_kernel(package, environ, keyed) == "1.0"
        _edit_helper(package, 2.0)
        # numba alone keeps the stale kernel; the keyed folder compiles the new helper.
        assert _run_kernel(package, environ, keyed) == ("2.0" if keyed else "1.0"), keyed


def test_the_key_follows_every_source_file(tmp_path):
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "one.py").write_text("X = 1\n")
    first = source_key(tmp_path)
    assert source_key(tmp_path) == first and len(first) == 16
    (tmp_path / "a" / "one.py").write_text("X = 2\n")
    second = source_key(tmp_path)
    (tmp_path / "two.py").write_text("")
    third = source_key(tmp_path)
    (tmp_path / "a" / "notes.txt").write_text("not a source")
    assert len({first, second, third}) == 3 and source_key(tmp_path) == third


def test_the_folder_lies_under_numba_cache_dir_or_the_user_cache(tmp_path):
    assert kernel_cache_folder("k1", {"NUMBA_CACHE_DIR": "/cache/numba"}) == Path("/cache/numba/k1")
    assert kernel_cache_folder("k1", {"NUMBA_CACHE_DIR": "/cache/numba/k1"}) == Path("/cache/numba/k1")
    user = kernel_cache_folder("k1", {"XDG_CACHE_HOME": str(tmp_path)})
    assert user == tmp_path / "jettison" / "numba" / "k1"


def test_importing_the_services_points_numba_at_the_keyed_folder(tmp_path):
    code = textwrap.dedent("""
        import os, sys
        import jettison.services
        from jettison.services.kernel_cache import source_key
        assert "numba" not in sys.modules  # the registry stays light
        import numba
        print(numba.config.CACHE_DIR == os.path.join(sys.argv[1], source_key()))
    """)
    environ = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", code, str(tmp_path)], env=environ, capture_output=True,
                          text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "True"
