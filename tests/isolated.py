"""Run calls that could loop forever in a separate interpreter with a time limit.

A regression that makes an engine call hang then fails its test (``subprocess.TimeoutExpired``)
instead of hanging the suite.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

HERE = Path(__file__).resolve().parent

_RUNNER = '''
import json, sys
sys.path.insert(0, {here!r})
{setup}
out = {{}}
for label, call in CASES.items():
    try:
        call()
        out[label] = ["returned", ""]
    except Exception as exc:
        out[label] = [type(exc).__name__, str(exc)]
print(json.dumps(out))
'''


def outcomes(setup: str, timeout: float = 120.0) -> dict[str, tuple[str, str]]:
    """Run ``setup`` (Python source defining ``CASES = {label: callable}``) in a fresh
    interpreter; ``{label: (exception type name or "returned", message)}``."""
    code = _RUNNER.format(here=str(HERE), setup=textwrap.dedent(setup))
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=timeout, cwd=HERE)
    if res.returncode != 0:
        raise AssertionError(f"the isolated run failed:\n{res.stderr}")
    return {k: tuple(v) for k, v in json.loads(res.stdout.strip().splitlines()[-1]).items()}
