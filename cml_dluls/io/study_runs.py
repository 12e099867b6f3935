"""Files of the runs of a study: input bytes, scratch run folders, output archives.

A study task is a pure function of the input files' bytes and the parameter values,
so a worker needs no shared file system: the driver reads the run folder's input
files once (:func:`read_input_files`), a worker lays them out in a scratch folder
(:func:`scratch_run_folder`), writes the deck with the parameters applied
(:func:`write_deck`), runs, and sends the outputs back as one compressed archive
(:func:`pack_outputs`), which the driver unpacks into ``STUDY/runs/<id>/``
(:func:`unpack_outputs`).  With a shared study folder the worker writes the outputs
there itself (:func:`copy_outputs`).
"""
from __future__ import annotations

import hashlib
import io
import shutil
import tarfile
import tempfile
from contextlib import contextmanager
from pathlib import Path

from ..errors import InputError

__all__ = ["read_input_files", "files_digest", "scratch_run_folder", "write_deck", "pack_outputs",
           "unpack_outputs", "copy_outputs", "output_names"]


def read_input_files(paths) -> dict[str, bytes]:
    """{file name: bytes} of the given input files (names are unique within a run folder)."""
    out = {}
    for p in paths:
        p = Path(p)
        try:
            out[p.name] = p.read_bytes()
        except OSError as exc:
            raise InputError(p, None, f"cannot read input file: {exc.strerror or exc}") from None
    return dict(sorted(out.items()))


def files_digest(files: dict[str, bytes]) -> dict[str, str]:
    """SHA-256 of every input file, by name."""
    return {name: hashlib.sha256(data).hexdigest() for name, data in sorted(files.items())}


@contextmanager
def scratch_run_folder(files: dict[str, bytes], prefix: str = "cml-dluls-run-"):
    """A temporary run folder holding ``files``; removed on exit."""
    with tempfile.TemporaryDirectory(prefix=prefix) as tmp:
        d = Path(tmp)
        for name, data in files.items():
            (d / name).write_bytes(data)
        yield d


def write_deck(deck, path) -> None:
    """Write ``deck`` to ``path`` in the dialect it was read from."""
    from .deck import DIALECTS
    Path(path).write_text(DIALECTS[deck.dialect].format(deck))


def output_names(folder, inputs) -> list[str]:
    """Names of the regular files in ``folder`` that are not among ``inputs``."""
    skip = set(inputs)
    return sorted(p.name for p in Path(folder).iterdir() if p.is_file() and p.name not in skip)


def pack_outputs(folder, names) -> bytes:
    """The files ``names`` of ``folder`` as one gzip-compressed tar archive."""
    buf = io.BytesIO()
    with tarfile.open(fileobj=buf, mode="w:gz") as tar:
        for name in names:
            tar.add(Path(folder) / name, arcname=name, recursive=False)
    return buf.getvalue()


def unpack_outputs(data: bytes, folder) -> None:
    """Write the files of an archive made by :func:`pack_outputs` into ``folder``."""
    d = Path(folder)
    d.mkdir(parents=True, exist_ok=True)
    with tarfile.open(fileobj=io.BytesIO(data), mode="r:gz") as tar:
        for member in tar.getmembers():
            name = Path(member.name).name
            if not member.isfile() or name != member.name:
                continue
            src = tar.extractfile(member)
            (d / name).write_bytes(src.read())


def copy_outputs(src, names, dest) -> None:
    """Copy the files ``names`` of ``src`` into the folder ``dest``."""
    d = Path(dest)
    d.mkdir(parents=True, exist_ok=True)
    for name in names:
        shutil.copyfile(Path(src) / name, d / name)
