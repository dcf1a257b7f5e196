"""Where a result came from: package versions, git commit, code version, attributes."""

from __future__ import annotations

import contextlib
import datetime as _dt
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from .. import __version__

__all__ = ["provenance_attrs", "package_versions", "git_commit", "code_version", "DOI",
           "REFERENCE"]

DOI = "https://doi.org/10.3390/aerospace12080675"
REFERENCE = ("Chen, J.; Wang, L.; Yang, Z. Wind-Induced Responses of Nonlinear Angular Motion "
             "for a Dual-Spin Rocket. Aerospace 2025, 12(8), 675. " + DOI)
_PACKAGES = ("numpy", "scipy", "numba", "llvmlite", "xarray", "pandas", "netCDF4", "matplotlib",
             "snakemake")


def package_versions() -> str:
    """``name=version`` of the Python and the scientific packages in use.

    numba and llvmlite are among them: the integration kernels are their machine code.
    """
    out = [f"python={sys.version.split()[0]}", f"dualspin={__version__}"]
    for name in _PACKAGES:
        with contextlib.suppress(metadata.PackageNotFoundError):
            out.append(f"{name}={metadata.version(name)}")
    return " ".join(out)


def git_commit() -> str:
    """The commit of the source tree (``+dirty`` if modified), or ``unknown``."""
    src = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=src, capture_output=True,
                                text=True, timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=src,
                               capture_output=True, text=True, timeout=10).stdout.strip()
        return commit + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        return "unknown"


def provenance_attrs(title: str, config_sha256: str, command: str = "") -> dict[str, str]:
    """Global attributes every output file carries."""
    now = _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ")
    return {
        "title": title,
        "source": f"dualspin {__version__}",
        "references": REFERENCE,
        "history": f"{now} created by dualspin {__version__}" + (f": {command}" if command else ""),
        "config_sha256": config_sha256,
        "git_commit": git_commit(),
        "package_versions": package_versions(),
        "Conventions": "CF-1.8",
    }


def code_version(*modules: str) -> str:
    """Version stamp of the code behind a result: 16 hex digits of a source digest.

    The digest (:func:`dualspin.sources.source_digest`) covers ``modules`` (dotted names,
    e.g. ``"dualspin.studies.phase"``, at least one), every module of the package they
    import, directly or through others, and the data files those modules declare;
    comments, docstrings and formatting do not count.  The package is the one this
    module belongs to, wherever it is imported from.
    """
    from ..sources import source_digest

    return source_digest(*modules, root=Path(__file__).resolve().parents[1])[:16]
