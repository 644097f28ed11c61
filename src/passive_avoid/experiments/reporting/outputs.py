"""Output folders that are replaced whole: a run never leaves a report beside half-written data.

:func:`staged_directory` yields an empty folder next to the destination; when the block
ends without an exception, the destination is replaced by it (two renames on the same file
system), otherwise it is deleted. An interrupted run therefore leaves either the previous
complete outputs or the new complete ones.
"""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from ...exceptions import InvalidParameterError


def check_output_dir(out: Path, name: str = "--out") -> Path:
    """``out`` as an absolute path, or :class:`InvalidParameterError` if it cannot be one:
    an existing file, or a folder that cannot be created or written to."""
    out = Path(out).expanduser().absolute()
    if out.exists() and not out.is_dir():
        raise InvalidParameterError(f"{name}: {out} is a file, expected a folder")
    parent = out.parent
    try:
        parent.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryDirectory(prefix=f".{out.name}.probe-", dir=parent):
            pass
    except OSError as error:
        raise InvalidParameterError(
            f"{name}: cannot write to {parent} ({error.strerror or error})"
        ) from error
    return out


@contextmanager
def staged_directory(out: Path) -> Iterator[Path]:
    """An empty folder that replaces ``out`` when the ``with`` block succeeds."""
    out = check_output_dir(out)
    staging = Path(tempfile.mkdtemp(prefix=f".{out.name}.new-", dir=out.parent))
    try:
        yield staging
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    previous = None
    if out.exists():
        previous = Path(tempfile.mkdtemp(prefix=f".{out.name}.old-", dir=out.parent))
        previous.rmdir()
        out.rename(previous)
    staging.rename(out)
    if previous is not None:
        shutil.rmtree(previous, ignore_errors=True)
