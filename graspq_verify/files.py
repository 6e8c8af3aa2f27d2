"""Reading files a user hands in: JSON, NPZ and CSV documents, refused whole when they are bad.

Every reader here turns whatever can go wrong with a file — it is missing, empty, a directory,
not UTF-8, not JSON or nested beyond the parser's depth, not an NPZ archive, an NPZ holding
pickled objects, a CSV with ragged rows — into one ``InvalidArgumentError`` (an
``InvalidGraspError`` for grasp fields) whose message names the file and what is wrong, never
a library's internal text.  ``check_keys`` refuses keys a format does not know, with a "did you
mean" from the known ones: a misspelt key (``centre_of_mass``) would otherwise be read as its
default and answer another question than the one asked.

Row numbers in messages are the file's own: the line number of a CSV row (``CsvTable.line``),
the index along the first axis of an NPZ or JSON array.
"""

from __future__ import annotations

import csv
import difflib
import json
import zipfile
from collections.abc import Collection, Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from . import validate
from .errors import InvalidArgumentError


def describe(path: Path) -> str:
    """What is at ``path`` when it is not a readable file (for the messages)."""
    if not path.exists():
        return "does not exist"
    if path.is_dir():
        return "is a directory"
    return "cannot be read"


def read_text(path: str | Path, field: str = "file") -> str:
    """The text of ``path`` as UTF-8."""
    path = Path(path)
    if not path.is_file():
        raise validate.error(field, f"{path} {describe(path)}")
    try:
        return path.read_bytes().decode("utf-8-sig")  # a byte-order mark is not content
    except OSError as exc:
        raise validate.error(field, f"cannot read {path}: {exc.strerror}") from None
    except UnicodeDecodeError as exc:
        raise validate.error(
            field, f"{path} is not UTF-8 text (byte {exc.start} is {exc.object[exc.start]:#04x})"
        ) from None


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    """A JSON object's pairs, refused when a key appears twice (the parser would keep the last
    and drop the first without a word)."""
    seen: dict[str, Any] = {}
    for key, value in pairs:
        if key in seen:
            raise _DuplicateKey(key)
        seen[key] = value
    return seen


class _DuplicateKey(ValueError):
    pass


def parse_json(text: str | bytes | bytearray, field: str, where: str) -> Any:
    """``json.loads(text)``; ``where`` names the document in the message.  A key given twice
    in one object is refused."""
    try:
        return json.loads(text, object_pairs_hook=_no_duplicates)
    except _DuplicateKey as exc:
        raise validate.error(field, f"{where} gives the key {exc.args[0]!r} twice") from None
    except json.JSONDecodeError as exc:
        raise validate.error(
            field, f"{where} is not valid JSON ({exc.msg}, line {exc.lineno})"
        ) from None
    except RecursionError:
        raise validate.error(field, f"{where} is nested too deeply to read as JSON") from None
    except UnicodeDecodeError:
        raise validate.error(field, f"{where} is not UTF-8 text") from None


def read_json(path: str | Path, field: str = "file") -> Any:
    """The JSON document in ``path``."""
    return parse_json(read_text(path, field), field, str(path))


def read_npz(path: str | Path, field: str = "file") -> dict[str, np.ndarray]:
    """Every array of the NPZ archive ``path``, loaded without unpickling anything."""
    path = Path(path)
    if not path.is_file():
        raise validate.error(field, f"{path} {describe(path)}")
    if path.stat().st_size == 0:
        raise validate.error(field, f"{path} is empty (0 bytes), not an NPZ archive")
    if not zipfile.is_zipfile(path):
        raise validate.error(
            field, f"{path} is not an NPZ archive (numpy.savez writes one; it is a zip file)"
        )
    data: dict[str, np.ndarray] = {}
    try:
        with np.load(path, allow_pickle=False) as npz:
            for key in npz.files:
                try:
                    data[key] = npz[key]
                except ValueError as exc:
                    if "pickle" in str(exc) or "Object arrays" in str(exc):
                        raise validate.error(
                            field,
                            f"{path}: entry {key!r} holds Python objects (pickled), which are "
                            "never loaded: store numbers or strings",
                        ) from None
                    raise
    except InvalidArgumentError:
        raise
    except (OSError, ValueError, EOFError, zipfile.BadZipFile, KeyError, RuntimeError) as exc:
        raise validate.error(
            field, f"{path} is a damaged NPZ archive ({type(exc).__name__})"
        ) from None
    return data


def json_record(text: Any, known: Collection[str], field: str, where: str) -> dict[str, Any]:
    """A JSON object of a record type (a certificate, a minimum-friction result) read from
    ``text``: JSON text only, one object, no key outside ``known``; every refusal names
    ``field`` (``parse_json``, ``check_keys``)."""
    if not isinstance(text, (str, bytes, bytearray)):
        raise InvalidArgumentError(field, f"expected JSON text, got {type(text).__name__}")
    data = parse_json(text, field, where)
    if not isinstance(data, dict):
        raise InvalidArgumentError(field, "must be a JSON object")
    check_keys(data, known, where, field=field)
    return data


def check_keys(
    keys: Iterable[str],
    known: Collection[str],
    where: str,
    field: str = "file",
    kind: type[InvalidArgumentError] = InvalidArgumentError,
) -> None:
    """Refuse any key of ``keys`` that is not in ``known`` with a ``kind`` error naming it
    (``err.field`` is the key) and the nearest known key as a suggestion."""
    for key in keys:
        if key in known:
            continue
        near = difflib.get_close_matches(str(key), [str(k) for k in known], n=1, cutoff=0.6)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise kind(
            str(key) if isinstance(key, str) and key else field,
            f"unknown key {key!r} in {where}{hint}; known keys: {', '.join(sorted(known))}",
        )


@dataclass(frozen=True)
class CsvTable:
    """A CSV file as read: the header, the data rows and each row's line number in the file
    (``#`` lines and blank lines are skipped, so data row ``r`` is at line ``lines[r]``)."""

    path: Path
    header: list[str]
    rows: list[list[str]]
    lines: list[int]

    def __len__(self) -> int:
        return len(self.rows)

    def __contains__(self, name: object) -> bool:
        return name in self.header

    def line(self, r: int) -> str:
        return f"line {self.lines[r]}"

    def text(self, name: str) -> list[str]:
        """The stripped cells of column ``name``."""
        if name not in self.header:
            raise validate.error(name, f"missing column in {self.path.name}")
        k = self.header.index(name)
        return [row[k].strip() for row in self.rows]

    def numbers(self, name: str) -> np.ndarray:
        """Column ``name`` as floats; an empty or non-numeric cell names its line."""
        out = np.empty(len(self.rows))
        for r, cell in enumerate(self.text(name)):
            try:
                if "_" in cell:  # Python's float() reads "1_0" as 10; a CSV cell means no such
                    raise ValueError(cell)
                out[r] = float(cell)
            except ValueError:
                what = "empty" if not cell else f"{cell!r}, not a number"
                raise validate.error(name, f"{self.path.name} {self.line(r)} is {what}") from None
        return out


def read_csv(path: str | Path, field: str = "file") -> CsvTable:
    """A CSV file with a header row; every row must have one cell per column."""
    path = Path(path)
    text = read_text(path, field)
    kept = [
        (number, line)
        for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]
    try:
        parsed = list(csv.reader([line for _, line in kept]))
    except csv.Error as exc:
        raise validate.error(field, f"{path} is not valid CSV ({exc})") from None
    if not parsed:
        raise validate.error(field, f"{path.name} has no header")
    header = [h.strip() for h in parsed[0]]
    if len(set(header)) != len(header):
        twice = next(h for h in header if header.count(h) > 1)
        raise validate.error(twice, f"{path.name} has the column {twice!r} twice")
    rows, lines = parsed[1:], [number for number, _ in kept[1:]]
    if not rows:
        raise validate.error(field, f"{path.name} has a header but no rows")
    for row, number in zip(rows, lines):
        if len(row) != len(header):
            raise validate.error(
                field,
                f"{path.name} line {number} has {len(row)} cells for {len(header)} columns",
            )
    return CsvTable(path, header, rows, lines)
