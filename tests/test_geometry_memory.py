"""`geometry` refuses a grid whose sampling cannot fit in the free memory (exit 2, one line),
instead of failing with a MemoryError half-way."""
from __future__ import annotations

from cml_dluls import cli
from cml_dluls.commands import geometry

from conftest import ORACLE


def test_a_grid_larger_than_the_free_memory_is_an_input_error(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(geometry, "_available_memory", lambda: 10 * 2**20)   # 10 MiB free
    rc = cli.main(["geometry", str(ORACLE / "steady-98"), "--nx", "2000", "--ny", "2000",
                   "--uniform", "--out", str(tmp_path / "geom.dat")])
    err = capsys.readouterr().err
    assert rc == 2
    lines = [ln for ln in err.splitlines() if ln.startswith("error:")]
    assert len(lines) == 1 and "GiB of memory" in lines[0] and "Traceback" not in err
    assert not (tmp_path / "geom.dat").exists()


def test_a_grid_that_fits_is_sampled(tmp_path, capsys):
    rc = cli.main(["geometry", str(ORACLE / "steady-98"), "--nx", "34", "--ny", "34",
                   "--uniform", "--out", str(tmp_path / "geom.dat")])
    assert rc == 0 and (tmp_path / "geom.dat").is_file()
