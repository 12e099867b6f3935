"""fileproc (ansys-substructure.md): every sample converts to expected/, bad/ writes nothing."""
from __future__ import annotations

import shutil

import numpy as np
import pytest

from cml_dluls.cli import main
from cml_dluls.errors import InputError
from cml_dluls.io.ansys import data_values, fortran_real, read_nlist, read_super_printout
from cml_dluls.io.suspension_files import read_suspension
from cml_dluls.suspension_models.fileproc import fileproc

from conftest import FILEPROC_SAMPLES

EXPECTED = FILEPROC_SAMPLES / "expected"
OUTPUTS = ("mass.txt", "stiffness.txt", "coords.txt")

SAMPLES = [  # folder, NNN, --format
    ("ansys-printout", "12", "ansys"),
    ("ansys-printout-variant", "12", "ansys"),
    ("hbmat", "12", "hbmat"),
    ("hb-scipy", None, "hbmat"),
    ("matrix-market", None, "mtx"),
    ("nastran-dmig", None, "dmig"),
    ("abaqus-matrix-input", None, "abaqus"),
]


def _assert_expected(out):
    for f in OUTPUTS:
        assert np.array_equal(np.loadtxt(out / f), np.loadtxt(EXPECTED / f)), f
    # DOF types are integer literals
    types = [line.split()[3] for line in (out / "coords.txt").read_text().splitlines()]
    assert types == [line.split()[3] for line in (EXPECTED / "coords.txt").read_text().splitlines()]
    assert all(t.isdigit() for t in types)


def test_every_input_folder_is_covered():
    folders = {p.name for p in FILEPROC_SAMPLES.iterdir() if p.is_dir()} - {"bad", "expected"}
    assert folders == {s[0] for s in SAMPLES}


@pytest.mark.parametrize("folder,nnn,fmt", SAMPLES)
def test_sample_converts_to_expected(tmp_path, folder, nnn, fmt):
    res = fileproc(FILEPROC_SAMPLES / folder, nnn, fmt, outdir=tmp_path)
    _assert_expected(tmp_path)
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(OUTPUTS)
    assert [(d.node, d.label) for d in res.dofs][6:8] == [(23, "UZ"), (140, "UX")]
    # the legacy-contract reader accepts what fileproc writes
    s = read_suspension(tmp_path, size=12)
    assert s.names == "v51" and s.dof_type.tolist() == [1, 2, 3, 4, 5, 6, 3, 1, 2, 3, 4, 5]


def test_cli_default_writes_into_dir_and_v64_names(tmp_path, capsys):
    work = tmp_path / "w"
    shutil.copytree(FILEPROC_SAMPLES / "ansys-printout", work)
    assert main(["fileproc", "12", "--dir", str(work), "--names", "both", "--write-dofmap"]) == 0
    _assert_expected(work)
    out = capsys.readouterr().out
    assert "12 DOFs on 3 nodes" in out and "ROTY" in out
    for f in ("susp_M.dat", "susp_K.dat", "susp_cords.dat", "dofmap.txt"):
        assert (work / f).is_file()
    assert np.array_equal(read_suspension(work, names="v64").stiffness,
                          np.loadtxt(EXPECTED / "stiffness.txt"))
    assert "140  ROTY    5" in (work / "dofmap.txt").read_text()


def _run_bad(tmp_path, name, capsys, *extra):
    out = tmp_path / "out"
    out.mkdir()
    rc = main(["fileproc", "12", "--dir", str(FILEPROC_SAMPLES / "bad" / name), "--out", str(out), *extra])
    err = capsys.readouterr().err
    return rc, err, out


def test_bad_truncated(tmp_path, capsys):
    rc, err, out = _run_bad(tmp_path, "truncated", capsys)
    assert rc == 2 and list(out.iterdir()) == []
    assert err.startswith("error: Super12.txt:137:")
    for part in ("mass matrix", "row 12", "node 140 ROTY", "6 of 12 values", "136"):
        assert part in err
    assert "Traceback" not in err


def test_bad_missing_node(tmp_path, capsys):
    rc, err, out = _run_bad(tmp_path, "missing-node", capsys)
    assert rc == 2 and list(out.iterdir()) == []
    assert err.startswith("error: coords12.txt:") and "node 140" in err and "rows 8-12" in err


def test_bad_rotated_node(tmp_path, capsys):
    rc, err, out = _run_bad(tmp_path, "rotated-node", capsys)
    assert rc == 2 and list(out.iterdir()) == []
    assert err.startswith("error: coords12.txt:8:") and "node 23" in err and "rotated" in err
    # by choice the user can downgrade it to a warning
    out2 = tmp_path / "out2"
    rc = main(["fileproc", "12", "--dir", str(FILEPROC_SAMPLES / "bad" / "rotated-node"),
               "--out", str(out2), "--allow-rotated", "--quiet"])
    assert rc == 0 and "warning:" in capsys.readouterr().err
    _assert_expected(out2)


def test_failure_keeps_previous_outputs(tmp_path):
    fileproc(FILEPROC_SAMPLES / "ansys-printout", "12", outdir=tmp_path)
    before = {f: (tmp_path / f).read_bytes() for f in OUTPUTS}
    (tmp_path / "mass.txt").write_text("old\n")
    before["mass.txt"] = b"old\n"
    with pytest.raises(InputError):
        fileproc(FILEPROC_SAMPLES / "bad" / "missing-node", "12", outdir=tmp_path)
    assert {f: (tmp_path / f).read_bytes() for f in OUTPUTS} == before
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(OUTPUTS)


def test_fortran_number_quirks():
    assert data_values(" 0.5094935E+05-0.1019193E+04 0.1234568-104") == [50949.35, -1019.193, 1.234568e-105]
    assert data_values("  1.0D-03 -2.5d+02") == [1e-3, -250.0]
    assert data_values(" ROW 1 NODE 7 UX") is None and data_values("   ") is None
    assert fortran_real("-0.0000000E+00") == 0.0 and np.signbit(fortran_real("-0.0000000E+00"))


def _printout(k, m, labels, lower=False, labelled=True, master=False):
    lines = [" 1", " TITLE LINE"]
    if master:
        lines += ["   MASTER DEGREES OF FREEDOM", "     ROW  NODE  LABEL"]
        lines += [f"  {i + 1:5d} {n:6d}  {lab}" for i, (n, lab) in enumerate(labels)]
    for name, a in (("STIFFNESS", k), ("MASS", m)):
        lines.append(f" *** SUPERELEMENT {name} MATRIX ***")
        for i, (n, lab) in enumerate(labels):
            if labelled:
                lines.append(f" ROW {i + 1:5d}   NODE {n:7d}   {lab}")
            row = a[i, :i + 1] if lower else a[i]
            lines += ["".join(f"{v:15.7E}" for v in row[j:j + 6]) for j in range(0, len(row), 6)]
    return "\n".join(lines) + "\n"


def _sample_model():
    k = np.loadtxt(EXPECTED / "stiffness.txt")
    m = np.loadtxt(EXPECTED / "mass.txt")
    labels = [(7, "UX"), (7, "UY"), (7, "UZ"), (7, "ROTX"), (7, "ROTY"), (7, "ROTZ"), (23, "UZ"),
              (140, "UX"), (140, "UY"), (140, "UZ"), (140, "ROTX"), (140, "ROTY")]
    return k, m, labels


def _dir_with(tmp_path, text):
    d = tmp_path / "in"
    d.mkdir()
    (d / "Super12.txt").write_text(text)
    shutil.copy(FILEPROC_SAMPLES / "ansys-printout" / "coords12.txt", d / "coords12.txt")
    return d


def test_lower_triangle_printout_is_rebuilt(tmp_path):
    k, m, labels = _sample_model()
    d = _dir_with(tmp_path, _printout(k, m, labels, lower=True))
    res = fileproc(d, "12", outdir=tmp_path / "o")
    np.testing.assert_allclose(res.susp.stiffness, k, rtol=1e-6)
    np.testing.assert_array_equal(res.susp.stiffness, res.susp.stiffness.T)
    assert any("lower triangle" in n for n in res.notes)


def test_unlabelled_rows_take_the_master_table(tmp_path):
    k, m, labels = _sample_model()
    d = _dir_with(tmp_path, _printout(k, m, labels, labelled=False, master=True))
    res = fileproc(d, "12", outdir=tmp_path / "o")
    assert [(x.node, x.label) for x in res.dofs] == labels
    np.testing.assert_allclose(res.susp.mass, m, rtol=1e-6)


def test_unlabelled_without_master_table_is_refused(tmp_path):
    k, m, labels = _sample_model()
    d = _dir_with(tmp_path, _printout(k, m, labels, labelled=False))
    with pytest.raises(InputError, match="HBMAT"):
        fileproc(d, "12", outdir=tmp_path / "o")
    assert not (tmp_path / "o").exists() or not list((tmp_path / "o").iterdir())


def test_unsymmetric_is_an_error_unless_symmetrize(tmp_path):
    k, m, labels = _sample_model()
    k = k.copy()
    k[0, 3] *= 1.01
    d = _dir_with(tmp_path, _printout(k, m, labels))
    with pytest.raises(InputError, match="not symmetric"):
        fileproc(d, "12", outdir=tmp_path / "o")
    res = fileproc(d, "12", outdir=tmp_path / "o", symmetrize=True)
    assert any("symmetrised" in w for w in res.warnings)
    np.testing.assert_array_equal(res.susp.stiffness, res.susp.stiffness.T)


def test_not_positive_definite_is_an_error(tmp_path):
    k, m, labels = _sample_model()
    k = k.copy()
    k[0, 7] = k[7, 0] = 2.0 * np.sqrt(k[0, 0] * k[7, 7])   # indefinite 2x2 minor
    d = _dir_with(tmp_path, _printout(k, m, labels))
    with pytest.raises(InputError, match="not positive definite"):
        fileproc(d, "12", outdir=tmp_path / "o")


def test_label_mismatch_between_blocks(tmp_path):
    k, m, labels = _sample_model()
    text = _printout(k, m, labels)
    head, tail = text.split("MASS MATRIX", 1)
    tail = tail.replace("NODE      23   UZ", "NODE      24   UZ", 1)
    d = _dir_with(tmp_path, head + "MASS MATRIX" + tail)
    with pytest.raises(InputError, match="mass matrix row 7 is node 24"):
        fileproc(d, "12", outdir=tmp_path / "o")


def test_parser_skips_damping_and_load_blocks():
    sup = read_super_printout(FILEPROC_SAMPLES / "ansys-printout-variant" / "Super12.txt")
    kinds = [b.kind for b in sup.blocks]
    assert kinds[:2] == ["stiffness", "mass"] and "damping" in kinds and "load" in kinds
    tab = read_nlist(FILEPROC_SAMPLES / "ansys-printout-variant" / "coords12.txt")
    assert tab.xyz[140] == (18.537, 0.0, 0.32) and tab.dsys == 0


def test_nlist_errors(tmp_path):
    p = tmp_path / "c.txt"
    p.write_text(" LIST ALL SELECTED NODES.   DSYS=      1\n  7  0.0 0.0 0.0\n")
    with pytest.raises(InputError, match="DSYS"):
        read_nlist(p)
    p.write_text("  7  0.0 0.0 0.0\n  7  1.0 0.0 0.0\n")
    with pytest.raises(InputError, match="listed twice") as e:
        read_nlist(p)
    assert e.value.line == 2


def test_harwell_boeing_rsa_with_rhs_and_abutting_fields(tmp_path):
    from cml_dluls.io.matrix_exports import read_harwell_boeing

    # 3x3 symmetric, lower triangle by columns; values in (2D12.4) with abutting minus signs
    text = (
        "TINY RSA                                                                KEY     \n"
        "             4             1             1             1             1\n"
        "RSA                        3             3             5             0\n"
        "(4I3)           (5I3)           (2D12.4)            (1D12.4)            \n"
        "F                          1             0\n"
        "  1  3  5  6\n"
        "  1  2  2  3  3\n"
        "  0.4000D+01-0.1000D+01\n"
        "  0.5000D+01-0.2000D+01\n"
        "  0.6000D+01\n"
        "  0.1000D+01\n")
    p = tmp_path / "k.matrix"
    p.write_text(text)
    a = read_harwell_boeing(p)
    np.testing.assert_array_equal(a, [[4, -1, 0], [-1, 5, -2], [0, -2, 6]])
    p.write_text(text.replace("RSA", "CSA"))
    with pytest.raises(InputError, match="not supported"):
        read_harwell_boeing(p)


def test_dmig_small_and_free_field(tmp_path):
    from cml_dluls.io.matrix_exports import read_dmig

    def card(*fields):
        return "".join(f"{f:<8s}" if i == 0 else f"{f:>8s}" for i, f in enumerate(fields)).rstrip() + "\n"

    p = tmp_path / "m.pch"
    p.write_text(
        "$ small field\n"
        + card("DMIG", "KAAX", "0", "6", "2")
        + card("DMIG", "KAAX", "10", "3", "", "10", "3", "2.0D+01") + card("+", "11", "3", "-5.0D+00")
        + card("DMIG", "KAAX", "11", "3", "", "11", "3", "3.0+1")
        + "DMIG,MAAX,0,6,2\n"
        "DMIG,MAAX,10,3,,10,3,1.0E-6\n"
        "DMIG,MAAX,11,3,,11,3,2.0E-6\n")
    mats = read_dmig(p)
    k, dofs, _ = mats["KAAX"]
    assert dofs == [(10, 3), (11, 3)]
    np.testing.assert_array_equal(k, [[20.0, -5.0], [-5.0, 30.0]])
    np.testing.assert_array_equal(mats["MAAX"][0], np.diag([1e-6, 2e-6]))


def test_abaqus_conflicting_duplicate_entry(tmp_path):
    from cml_dluls.io.matrix_exports import read_abaqus_matrix

    p = tmp_path / "k.mtx"
    p.write_text("1,3, 1,3, 2.0\n2,3, 1,3, -1.0\n2,3, 1,3, -1.5\n2,3, 2,3, 2.0\n")
    with pytest.raises(InputError, match="given twice") as e:
        read_abaqus_matrix(p)
    assert e.value.line == 3
