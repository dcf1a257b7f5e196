"""The errors of reading inputs and writing outputs that the command line reports plainly.

* :class:`InputError` — a file given as input is missing, empty, not of its format, or
  lacks a variable or column its reader needs.  The message starts with the file.
* :class:`DiskFullError` — an output could not be written because its file system is
  full (``ENOSPC``) or the user's quota is spent (``EDQUOT``).  The message starts with
  ``disk full while writing <path>``.
* :class:`Interrupted` — SIGINT or SIGTERM arrived while an output was being written;
  the temporary file has been removed.  Like :class:`KeyboardInterrupt` it derives from
  :class:`BaseException`, so ``except Exception`` does not swallow it.
"""

from __future__ import annotations

import errno
import os
import signal

__all__ = ["InputError", "DiskFullError", "Interrupted", "DISK_FULL_ERRNOS"]

#: ``errno`` values meaning "no room left": a full file system or an exceeded quota.
DISK_FULL_ERRNOS = frozenset({errno.ENOSPC, errno.EDQUOT})


class InputError(ValueError):
    """An input file cannot be used; the message names the file and what is wrong."""


class DiskFullError(OSError):
    """An output could not be written for lack of room on its file system."""

    def __init__(self, path: str | os.PathLike, cause: BaseException, detail: str = ""):
        reason = (cause.strerror if isinstance(cause, OSError) and cause.strerror
                  else str(cause) or type(cause).__name__)
        super().__init__(f"disk full while writing {os.fspath(path)}: {reason}"
                         + (f" ({detail})" if detail else ""))
        code = getattr(cause, "errno", None)
        self.errno = code if code in DISK_FULL_ERRNOS else errno.ENOSPC
        self.path = os.fspath(path)     # not ``filename``: OSError would reformat the text


class Interrupted(BaseException):
    """A termination signal (``signum``) arrived while an output was being written."""

    def __init__(self, signum: int):
        self.signum = int(signum)
        super().__init__(f"interrupted by {signal.Signals(self.signum).name}")
