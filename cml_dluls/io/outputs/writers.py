"""Writers of the legacy output files (``docs/file-formats.md`` section 7).

Two kinds of files:

* **time histories** (§7.1 and the v5.1 set of ``docs/file-formats.md`` §3):
  one row per write, first value the time.  :class:`OutputSet` opens the
  files a run needs (§7.3), hands out one :class:`TimeHistoryWriter` per file,
  and every row is flushed as soon as it is written, so an interrupted run
  leaves valid files up to the last step.  Each file's columns are named
  (:class:`~.catalogue.FileSpec`), so a caller may write positionally or by
  name.  A *staged* set keeps its rows in memory until :meth:`OutputSet.commit`
  opens every file (all of them before truncating any), so a run that fails
  before its first step leaves the files of an earlier run as they were.
* **field and snapshot files** (§7.2): whole arrays written at one moment
  (topography, pressure snapshots, disk mesh): the ``write_*`` functions at
  the end of this module (x.dat/y.dat: :func:`cml_dluls.io.grid_files.write_grid_files`).

The writers take numbers only: every value is passed already in the file's
unit and sign convention (listed per column in :mod:`.catalogue`); unit
conversions, sign flips, clamps and index maps are the caller's (physics)
business.  Formatting is exact gfortran output (:mod:`..fortran_format`).

Every row goes to the file in one ``write`` call; when the disk fills up mid-row
the file is cut back to its last complete row before the error propagates, so a
reader never sees a partial row.
"""
from __future__ import annotations

import os
import struct
from pathlib import Path
from typing import Sequence

import numpy as np

from ..fortran_format import fortran_format
from .catalogue import (FMT_DISK_ELEM, FMT_DISK_NODE, FMT_DISKTOP_K, FMT_FIELD, FMT_FLOOR,
                        TIME_HISTORY_ORDER, FileSpec)
from .schedule import OutputOptions, files_for_options, writes_at

__all__ = ["TimeHistoryWriter", "OutputSet", "RUN_FIELD_FILES", "write_field", "write_topog",
           "write_pressure_field", "write_final_fields", "write_disktop", "write_floor_samples",
           "write_disk_mesh"]


#: the field and snapshot files a run writes (§7.2; x.dat/y.dat may be inputs)
RUN_FIELD_FILES = ("topog", "press1", "press2", "press3", "press4", "presf_ABS", "presf_cont",
                   "disktop", "disktop1", "disktop2", "disktop3", "xfw", "wave3d", "xfa", "asper3d")


def _descriptor_text(d) -> str:
    """The edit descriptor ``d`` as format text (``E16.9``, ``E12.6E2``, ``I1``)."""
    if d.kind == "I":
        return f"I{d.w}"
    return f"{d.kind}{d.w}.{d.d}" + ("" if d.e is None else f"E{d.e}")


def _open_for_writing(path: Path, truncate: bool) -> int:
    """A write-only descriptor of ``path`` (created if missing, emptied if ``truncate``)."""
    flags = os.O_WRONLY | os.O_CREAT | (os.O_TRUNC if truncate else 0) | getattr(os, "O_CLOEXEC", 0)
    return os.open(path, flags, 0o666)


def _write_rows(fd: int, data: bytes, size: int) -> int:
    """Append ``data`` (whole rows) to the file ``fd`` holding ``size`` bytes; returns the
    new size.  On an error (a full disk) the file is cut back to its last complete row
    and the error propagates."""
    done = 0
    try:
        done = os.write(fd, data)
        while done < len(data):
            done += os.write(fd, memoryview(data)[done:])
    except BaseException:
        keep = size + data.rfind(b"\n", 0, done) + 1
        try:
            os.ftruncate(fd, keep)
            os.lseek(fd, keep, os.SEEK_SET)
        except OSError:
            pass
        raise
    return size + done


class TimeHistoryWriter:
    """One open time-history file; every :meth:`write` appends one ``WRITE`` and flushes.

    ``write(t, a, b, ...)`` takes the values in column order;
    ``write_named(t=..., fh=...)`` takes them by column name (all required).
    Integer columns (status flags) are written with ``I1``.  Vector files
    (w_disk, ...) accept ``write(t, array)``.
    """

    def __init__(self, path: str | os.PathLike, spec: FileSpec, flush: bool = True,
                 staged: bool = False):
        self.path = Path(path)
        self.spec = spec
        self._fmt = spec.format
        self._n = len(spec.columns)
        self._flush = flush
        self._int_cols = tuple(i for i, c in enumerate(spec.columns) if c.integer)
        # rows whose values after the first (the time) have the bits of the previous row's
        # reuse that row's text after the first field (a field's text depends on its value
        # only, and the first field is always w characters wide)
        self._tail_key = struct.Struct(f"<{self._n - 1}d") if self._n > 1 else None
        self._last_key: bytes | None = None
        self._last_tail = ""
        plan = self._fmt.plan(self._n)
        self._head_len = len(plan.before[0]) + plan.descs[0].w
        self._head = fortran_format("(" + _descriptor_text(plan.descs[0]) + ")")
        self._head_before = plan.before[0]
        self._fd: int | None = None
        self._closed = False
        self._size = 0                      # bytes of complete rows in the file
        self._pending: list[bytes] = []     # rows not yet in the file
        self.rows = 0
        if not staged:
            self.attach(_open_for_writing(self.path, truncate=True))

    def attach(self, fd: int) -> None:
        """Write into the open (empty) file ``fd`` from now on, starting with the rows
        held so far."""
        self._fd = fd
        self._size = 0
        self._drain()

    def _drain(self, fd: int | None = None) -> None:
        fd = self._fd if fd is None else fd
        if self._pending and fd is not None:
            data = b"".join(self._pending)
            self._pending = []
            self._write_out(fd, data)

    def _write_out(self, fd: int, data: bytes) -> None:
        """Whole rows ``data`` to ``fd``; an error names this file."""
        try:
            self._size = _write_rows(fd, data, self._size)
        except OSError as exc:
            if exc.filename is None:
                exc.filename = str(self.path)
            raise

    def row_bytes(self) -> int:
        """Length in bytes of one row of this file (an estimate for vector files)."""
        return len(self._line([0] * self._n)) + 1

    def _line(self, values: Sequence) -> str:
        if len(values) != self._n:
            if len(values) == 2 and self.spec.group == "D" and self.spec.stem in ("w_disk", "disk_intf", "w_FDB"):
                values = [values[0], *np.asarray(values[1], dtype=float).ravel().tolist()]
            if len(values) != self._n:
                raise ValueError(f"{self.spec.filename}: {len(values)} values, expected {self._n} "
                                 f"({', '.join(self.spec.names)})")
        if self._int_cols:
            values = list(values)
            for i in self._int_cols:
                values[i] = int(values[i])
        key = None
        if self._tail_key is not None:
            try:
                key = self._tail_key.pack(*values[1:])
            except (struct.error, TypeError, OverflowError):
                key = None
            if key is not None and key == self._last_key:
                return self._head_before + self._head.write(values[:1]) + self._last_tail
        text = self._fmt.write(values)
        if key is not None:
            self._last_key, self._last_tail = key, text[self._head_len:]
        return text

    def _append(self, text: str, n: int) -> None:
        if self._closed:
            raise ValueError(f"{self.spec.filename} is closed")
        self._pending.append(text.encode("ascii"))
        self.rows += n
        if self._flush or len(self._pending) >= 256:
            self._drain()

    def write(self, *values) -> None:
        """Append one row (values in column order, in the column units)."""
        text = self._line(values) + "\n"
        fd = self._fd
        if fd is None or not self._flush or self._pending or self._closed:
            self._append(text, 1)
            return
        self.rows += 1
        self._write_out(fd, text.encode("ascii"))

    def write_named(self, **values) -> None:
        """Append one row given by column name."""
        names = self.spec.names
        missing = [n for n in names if n not in values]
        extra = [k for k in values if k not in names]
        if missing or extra:
            raise KeyError(f"{self.spec.filename}: missing columns {missing}, unknown {extra}")
        self.write(*[values[n] for n in names])

    def write_rows(self, rows: np.ndarray) -> None:
        """Append many rows at once (a 2-D array, columns in order)."""
        if self._closed:
            raise ValueError(f"{self.spec.filename} is closed")
        arr = np.asarray(rows, dtype=float)
        if arr.ndim != 2 or arr.shape[1] != self._n:
            raise ValueError(f"{self.spec.filename}: rows must be N x {self._n}")
        if arr.shape[0] == 0:
            return
        self._append("\n".join(self._fmt.write_rows(arr)) + "\n", arr.shape[0])

    def close(self) -> None:
        """Write the rows held (unless the file was never opened) and close the file."""
        if self._closed:
            return
        self._closed = True
        fd, self._fd = self._fd, None
        if fd is None:
            return
        try:
            self._drain(fd)
        finally:
            os.close(fd)

    @property
    def closed(self) -> bool:
        return self._closed


class OutputSet:
    """The legacy output files of one run, open for writing (§7.1 and §7.3).

    ``OutputSet(directory, OutputOptions(...))`` creates (truncates) every file
    the options call for, as the legacy ``initws`` does with STATUS='UNKNOWN'
    and REWIND; files opened but never written stay empty.  Access a file's
    writer with ``out["fhhist"]`` (or ``out["fhhist.dat"]``) and write rows
    with ``out["fhhist"].write(t, ...)`` or ``out.write("fhhist", t, ...)``.
    The write schedule (groups A-D of §7.0: which step writes which
    file) is the time stepper's; :attr:`GROUPS` lists the files per group.

    With ``staged=True`` no file is touched until :meth:`commit`: the rows (and a
    pressure snapshot) written before are held in memory.  :meth:`close` without a
    commit discards them.

    Use as a context manager, or call :meth:`close`.  Rows are flushed as they
    are written.
    """

    def __init__(self, directory: str | os.PathLike, options: OutputOptions | None = None,
                 flush: bool = True, staged: bool = False):
        self.directory = Path(directory)
        self.options = options or OutputOptions()
        self.directory.mkdir(parents=True, exist_ok=True)
        self.writers: dict[str, TimeHistoryWriter] = {}
        self.committed = not staged
        # pressure snapshots press1..4: created when outp_opt != 0 (init.f),
        # filled (and closed) by write_pressure_snapshot when outp_opt = 1
        self._press_files = (1, 2, 3, 4) if self.options.outp_opt != 0 else ()
        self._press_pending: set[int] = set(self._press_files)
        self._press_staged: dict[int, np.ndarray] = {}
        try:
            for spec in files_for_options(self.options):
                self.writers[spec.stem] = TimeHistoryWriter(self.directory / spec.filename, spec,
                                                            flush, staged=staged)
            if not staged:
                for k in self._press_files:
                    (self.directory / f"press{k}.dat").open("w").close()
        except BaseException:
            self.close()
            raise

    @property
    def filenames(self) -> list[str]:
        """The names of the files this set writes (time histories, press1-4)."""
        names = [w.spec.filename for w in self.writers.values()]
        return names + [f"press{k}.dat" for k in self._press_files]

    def bytes_per_step(self) -> int:
        """Bytes one coarse step adds to the time-history files (every file one row)."""
        return sum(w.row_bytes() for w in self.writers.values())

    def commit(self, keep: Sequence[str] = ()) -> None:
        """Open every file of a staged set, then truncate them and write the rows held.

        Every file is opened (created if missing) before any is truncated: when one
        cannot be opened, the files created so far are removed again and the others are
        left as they were.  Then the output files of the catalogue that this run does
        not write now (:data:`RUN_FIELD_FILES`, time histories of other options) are
        removed, except the names in ``keep`` (written by the caller), so no file of an
        earlier run is left beside the new ones; the end-of-run fields are written again
        when the run completes."""
        if self.committed:
            return
        targets = [(w.path, w) for w in self.writers.values()]
        targets += [(self.directory / f"press{k}.dat", None) for k in self._press_files]
        fds: list[tuple[int, TimeHistoryWriter | None]] = []
        created: list[Path] = []
        try:
            for path, w in targets:
                existed = os.path.lexists(path)
                fds.append((_open_for_writing(path, truncate=False), w))
                if not existed:
                    created.append(path)
        except BaseException:
            for fd, _ in fds:
                os.close(fd)
            for path in created:
                try:
                    path.unlink()
                except OSError:
                    pass
            raise
        self.committed = True
        for fd, w in fds:
            os.ftruncate(fd, 0)
        for fd, w in fds:
            if w is None:
                os.close(fd)
            else:
                w.attach(fd)
        ours = {p.name for p, _ in targets} | set(keep)
        stale = [f"{stem}.dat" for stem in TIME_HISTORY_ORDER] + [f"{stem}.dat" for stem in RUN_FIELD_FILES]
        for name in stale:
            path = self.directory / name
            if name not in ours and path.is_file():
                path.unlink()
        for k in sorted(self._press_staged):
            write_pressure_field(self.directory / f"press{k}.dat", self._press_staged.pop(k))
            self._press_pending.discard(k)

    # -- access -------------------------------------------------------------
    def __getitem__(self, name: str) -> TimeHistoryWriter:
        stem = name[:-4] if name.endswith(".dat") else name
        try:
            return self.writers[stem]
        except KeyError:
            raise KeyError(f"output file {name!r} is not written by this run "
                           f"(open: {', '.join(self.writers)})") from None

    def __contains__(self, name: str) -> bool:
        stem = name[:-4] if name.endswith(".dat") else name
        return stem in self.writers

    def __iter__(self):
        return iter(self.writers)

    def write(self, name: str, *values) -> None:
        self[name].write(*values)

    def write_named(self, name: str, **values) -> None:
        self[name].write_named(**values)

    def due(self, event: str) -> list[str]:
        """The open files that get a row at ``event`` (:func:`writes_at`)."""
        return [stem for stem, w in self.writers.items() if writes_at(w.spec, event)]

    @property
    def groups(self) -> dict[str, list[str]]:
        """Open files per write-schedule group ('A', 'B', 'C', 'D')."""
        out: dict[str, list[str]] = {}
        for stem, w in self.writers.items():
            out.setdefault(w.spec.group, []).append(stem)
        return out

    # -- snapshots ------------------------------------------------------------
    def write_pressure_snapshot(self, k: int, rows: np.ndarray) -> None:
        """Fill press{k}.dat once (§7.2): ny rows x nx values of P - 1."""
        if k not in (1, 2, 3, 4):
            raise ValueError("pressure snapshots are press1..press4")
        if self.options.outp_opt != 1:
            raise ValueError("press1-4.dat are filled only with outp_opt = 1")
        if k not in self._press_pending or k in self._press_staged:
            raise ValueError(f"press{k}.dat was already written")
        if not self.committed:
            self._press_staged[k] = np.array(rows, dtype=float)
            return
        write_pressure_field(self.directory / f"press{k}.dat", rows)
        self._press_pending.discard(k)

    def close(self) -> None:
        """Close every file (a staged set that was never committed writes nothing)."""
        for w in self.writers.values():
            w.close()

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# ----------------------------------------------------------------------------
# field and snapshot files (§7.2)
# ----------------------------------------------------------------------------

def write_field(path: str | os.PathLike, rows, fmt: str = FMT_FIELD) -> None:
    """Write one ``WRITE`` per row of ``rows`` with the Fortran format ``fmt``.

    ``rows`` is a 2-D array (or a sequence of 1-D arrays of any lengths); a
    1-D array is one row.  Long rows wrap as the format's reversion dictates.
    """
    f = fortran_format(fmt)
    if isinstance(rows, np.ndarray) and rows.ndim == 1:
        rows = rows[None, :]
    lines: list[str]
    if isinstance(rows, np.ndarray) and rows.ndim == 2:
        lines = f.write_rows(rows)
    else:
        lines = [f.write(list(np.asarray(r).ravel().tolist())) for r in rows]
    fd = _open_for_writing(Path(path), truncate=True)
    try:
        if lines:
            _write_rows(fd, ("\n".join(lines) + "\n").encode("ascii"), 0)
    finally:
        os.close(fd)


def write_topog(path: str | os.PathLike, rows) -> None:
    """topog.dat: nx rows (x index i) x ny values (y index j) of -hm*recess (m)."""
    write_field(path, np.asarray(rows, dtype=float), FMT_FIELD)


def write_pressure_field(path: str | os.PathLike, rows) -> None:
    """press1-4.dat / presf_ABS.dat / presf_cont.dat: ny rows (j) x nx values (i)."""
    write_field(path, np.asarray(rows, dtype=float), FMT_FIELD)


def write_final_fields(directory: str | os.PathLike, p_minus_1_rows, p_contact_rows,
                       disktop_rows=None) -> None:
    """End-of-run fields: presf_ABS.dat, presf_cont.dat and (with disk roughness) disktop.dat."""
    d = Path(directory)
    write_pressure_field(d / "presf_ABS.dat", p_minus_1_rows)
    write_pressure_field(d / "presf_cont.dat", p_contact_rows)
    if disktop_rows is not None:
        write_field(d / "disktop.dat", np.asarray(disktop_rows, dtype=float), FMT_FIELD)


def write_disktop(path: str | os.PathLike, rows, snapshot: bool = False) -> None:
    """disktop.dat (``1010(E16.9,1X)``) or, with ``snapshot``, disktop1-3.dat (``300(E16.9,1X)``)."""
    write_field(path, np.asarray(rows, dtype=float), FMT_DISKTOP_K if snapshot else FMT_FIELD)


def write_floor_samples(directory: str | os.PathLike, kind: str, abscissae, elevation_rows) -> None:
    """xfw.dat + wave3d.dat (kind 'wave') or xfa.dat + asper3d.dat (kind 'asper'), ``300(E12.3,1X)``."""
    d = Path(directory)
    names = {"wave": ("xfw.dat", "wave3d.dat"), "asper": ("xfa.dat", "asper3d.dat")}[kind]
    write_field(d / names[0], np.asarray(abscissae, dtype=float)[None, :], FMT_FLOOR)
    write_field(d / names[1], np.asarray(elevation_rows, dtype=float), FMT_FLOOR)


def write_disk_mesh(directory: str | os.PathLike, r, theta, elements) -> None:
    """disk_node.dat (r, theta per line, ``E12.6E2,3X,E12.6E2``) and disk_elem.dat (``4(I6,3X)``)."""
    d = Path(directory)
    nodes = np.column_stack([np.asarray(r, dtype=float), np.asarray(theta, dtype=float)])
    write_field(d / "disk_node.dat", nodes, FMT_DISK_NODE)
    write_field(d / "disk_elem.dat", np.asarray(elements, dtype=np.int64), FMT_DISK_ELEM)
