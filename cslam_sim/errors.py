"""Error types shared by every stage.

``ConfigError`` names the offending field path (``vehicles.1.speed_mps``) or file; the
CLI prints it as one line and exits 2. ``OutputError`` names a file that could not be
written once the run had started (a full disk, a permission taken away); the CLI prints
it as one line and exits 1. ``DecodeError`` is raised by codecs for payloads
that are truncated or structurally invalid.
"""

from __future__ import annotations


class CslamSimError(Exception):
    """Base class of the errors this package raises on purpose."""


class ConfigError(CslamSimError, ValueError):
    """Bad user input: a scenario field or a file.

    ``where`` is a dotted field path (``terrain.path``) or a file name; the message says
    what is wrong with it. ``str(err)`` is the one line the CLI prints.
    """

    def __init__(self, where: str, message: str) -> None:
        self.where = where
        self.message = message
        super().__init__(f"{where}: {message}" if where else message)


class OutputError(CslamSimError):
    """A file could not be written during or after a run (disk full, permission, I/O).

    ``where`` is the file; ``str(err)`` is the one line the CLI prints."""

    def __init__(self, where: str, message: str) -> None:
        self.where = where
        self.message = message
        super().__init__(f"{where}: {message}" if where else message)


def write_failure(exc: BaseException) -> str | None:
    """The reason, in a few words, when ``exc`` is a file system's refusal to write (a full
    disk or quota, a read-only file system, a permission, an I/O error), else None."""
    import errno
    import sqlite3

    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EFBIG):
        return "the disk is full"
    if isinstance(exc, OSError) and exc.errno in (errno.EROFS, errno.EACCES, errno.EPERM):
        return f"not allowed to write ({exc.strerror})"
    if isinstance(exc, OSError) and exc.errno == errno.EIO:
        return "input/output error"
    if isinstance(exc, sqlite3.OperationalError):
        text = str(exc)
        if "full" in text:
            return "the disk is full"
        if "readonly" in text or "read-only" in text or "unable to open" in text or "disk I/O" in text:
            return f"cannot write ({text})"
    return None


class DecodeError(CslamSimError, ValueError):
    """A codec payload is truncated, wrongly sized or structurally invalid."""
