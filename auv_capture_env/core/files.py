"""Output files that are complete or absent: atomic replacement, and journals of whole records.

Two kinds of output, two rules:

* **Finished files** (results, tables, PNG, GIF, MP4) are written through
  :func:`atomic_path` / :func:`write_text_atomic`: into a temporary file in
  the same folder, flushed to disk and renamed onto the final name only when
  complete. A failure or an interrupt removes the temporary file, so the
  final name holds either the previous file or the new one, never a part.
* **Journals** (``results.jsonl``, ``run --json PATH``, the baselines'
  records) grow while a run goes on, so that a killed run keeps what it
  finished: :class:`Journal` appends one whole JSON line per record with a
  single write and flushes it; a failed write is cut back to the last whole
  record. :func:`read_journal` returns the whole records and says whether a
  truncated last line (a kill in the middle of a write) was skipped.

It imports nothing else of the package.
"""

from __future__ import annotations

import json
import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

__all__ = ["Journal", "JournalContents", "JournalError", "atomic_path", "read_journal", "write_text_atomic"]


class JournalError(ValueError):
    """A journal line that is not a JSON object, other than a truncated last line (naming the file and line)."""


def _fsync(path: Path) -> None:
    with open(path, "rb") as f:
        os.fsync(f.fileno())


@contextmanager
def atomic_path(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` to write through; renamed onto ``path`` when the block succeeds.

    The temporary name keeps the suffix (writers that pick a format by
    suffix still work) and starts with a dot. On any exception, interrupts
    included, it is removed and the exception goes on; ``path`` is then left
    as it was.

    Raises:
        OSError: The folder does not exist or is not writable, or the disk is full.
    """
    target = Path(path)
    while True:  # a fresh name, made with the umask's permissions (as the final file would be)
        partial = target.with_name(f".{target.stem}.{secrets.token_hex(4)}.partial{target.suffix}")
        try:
            os.close(os.open(partial, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            break
        except FileExistsError:
            continue
    try:
        yield partial
        _fsync(partial)
        os.replace(partial, target)
    except BaseException:
        partial.unlink(missing_ok=True)
        raise


def write_text_atomic(path: str | Path, text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` through :func:`atomic_path`; the path written."""
    with atomic_path(path) as partial:
        partial.write_text(text, encoding="utf-8")
    return Path(path)


@dataclass
class JournalContents:
    """What :func:`read_journal` found.

    Attributes:
        records: The whole records, in order (the header line excluded).
        header: The first line, when it is a header (a dict with the ``header_key``), else ``None``.
        truncated: A last line without its newline was skipped (a write that did not finish).
        size: Bytes of the whole lines (where an append may continue).
    """

    records: list[dict[str, Any]] = field(default_factory=list)
    header: dict[str, Any] | None = None
    truncated: bool = False
    size: int = 0


def read_journal(path: str | Path, header_key: str | None = None) -> JournalContents:
    """The whole records of a journal; a missing file has none.

    Args:
        path: The JSON-lines file.
        header_key: A first line that is an object with this key is the header, not a record.

    Raises:
        JournalError: A whole line that is not a JSON object (the file was
            written by something else, or mended by hand).
    """
    file = Path(path)
    out = JournalContents()
    if not file.exists():
        return out
    data = file.read_bytes()
    out.size = data.rfind(b"\n") + 1  # 0 when there is no whole line
    out.truncated = bool(data[out.size :].strip())
    for number, line in enumerate(data[: out.size].split(b"\n"), start=1):
        if not line.strip():
            continue
        try:
            value = json.loads(line)
        except ValueError:
            raise JournalError(f"{file}: line {number} is not a JSON record") from None
        if not isinstance(value, dict):
            raise JournalError(f"{file}: line {number} is not a JSON object")
        if number == 1 and header_key is not None and header_key in value:
            out.header = value
        else:
            out.records.append(value)
    return out


class Journal:
    """An append-only JSON-lines file: one whole record per write, flushed.

    Args:
        path: The file.
        keep: Bytes of the existing file to keep (:attr:`JournalContents.size`,
            cutting off a truncated last line); ``0`` starts it empty.
        header: A first line to write when the file starts empty.

    Raises:
        OSError: The file cannot be opened or written.
    """

    def __init__(self, path: str | Path, keep: int = 0, header: dict[str, Any] | None = None) -> None:
        self.path = Path(path)
        self._fd = os.open(self.path, os.O_WRONLY | os.O_CREAT, 0o666)
        try:
            os.ftruncate(self._fd, keep)
            os.lseek(self._fd, keep, os.SEEK_SET)
            if keep == 0 and header is not None:
                self.append(header)
        except BaseException:
            os.close(self._fd)
            raise

    def append(self, record: dict[str, Any]) -> None:
        """Write ``record`` as one line; on a failed write, cut the file back to the last whole record.

        Raises:
            OSError: The write failed (disk full, file-size limit); the file then ends on a whole record.
        """
        data = (json.dumps(record) + "\n").encode("utf-8")
        start = os.lseek(self._fd, 0, os.SEEK_CUR)
        try:
            view = memoryview(data)
            while view:
                view = view[os.write(self._fd, view) :]
        except BaseException:
            try:
                os.ftruncate(self._fd, start)
                os.lseek(self._fd, start, os.SEEK_SET)
            except OSError:
                pass
            raise

    def close(self) -> None:
        """Flush to disk and close (idempotent)."""
        if self._fd >= 0:
            try:
                os.fsync(self._fd)
            except OSError:
                pass
            finally:
                os.close(self._fd)
                self._fd = -1

    def __enter__(self) -> Journal:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
