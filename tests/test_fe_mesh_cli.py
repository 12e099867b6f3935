"""``cml-dluls fe-mesh`` and ``--fe-mesh FILE``: the adapted FE mesh as a file (docs/cli.md,
docs/file-formats.md §10).  Small meshes: a coarse dense-edge start (0.02, 0.08 L) and node
budgets of a few thousand on the oracle's flying deck."""
from __future__ import annotations

import numpy as np
import pytest

from conftest import ORACLE
from cml_dluls.airbearing.fe import mesh as M
from cml_dluls.cli import build_parser, main
from cml_dluls.errors import InputError
from cml_dluls.io.fe_mesh_file import FORMAT, read_fe_mesh, write_fe_mesh

FLYING = ORACLE / "flying"
FLYING_RUN = FLYING / "expected-corrected"          # a run of the deck: its fhhist.dat
COARSE = "0.02,0.08"


def _cli(capsys, *args):
    """``cml-dluls ARGS`` in this process: (exit status, stdout, stderr)."""
    try:
        rc = main([str(a) for a in args])
    except SystemExit as exc:          # a command-line error (argparse exits)
        rc = exc.code
    out, err = capsys.readouterr()
    return rc, out, err


@pytest.fixture(scope="module")
def deck_mesh(tmp_path_factory):
    """``fe-mesh FLYING --at deck --max-nodes 3000`` from the coarse start: (file, stdout)."""
    path = tmp_path_factory.mktemp("mesh") / "deck.npz"
    rc = main(["fe-mesh", str(FLYING), "--at", "deck", "--fe-mesh", COARSE,
               "--max-nodes", "3000", "--save", str(path)])
    assert rc == 0
    return path


def _coarse_model():
    from cml_dluls.case import read_case
    from cml_dluls.profiles import CORRECTED
    from cml_dluls.simulation.setup import build_model
    return build_model(read_case(FLYING), CORRECTED, air_bearing="fe",
                       fe_mesh=M.MeshOptions(edge_h=0.02, h_max=0.08))


def test_mesh_file_round_trip(tmp_path):
    """Written and read back, the arrays are equal (dtype and values), the width too."""
    mesh = M.rectangle_mesh(0.8, 0.05)
    lines = np.array([[0, 1], [1, 2]])
    p = write_fe_mesh(tmp_path / "m.npz", mesh.nodes, mesh.tris, lines, 0.8, "a note")
    a = read_fe_mesh(p)
    np.testing.assert_array_equal(a.nodes, mesh.nodes)
    np.testing.assert_array_equal(a.tris, mesh.tris)
    np.testing.assert_array_equal(a.lines, lines)
    assert a.yl == 0.8 and a.note == "a note" and a.tris.dtype == np.int64
    back = M.FEMesh(a.nodes, a.tris, a.lines, a.yl)
    np.testing.assert_array_equal(back.boundary, mesh.boundary)


def _bad_files(tmp_path):
    mesh = M.rectangle_mesh(0.8, 0.1)
    good = dict(format=np.array(FORMAT), version=np.array(1), nodes=mesh.nodes,
                tris=mesh.tris, lines=np.zeros((0, 2), int), yl=np.array(0.8))
    cases = {
        "text.npz": None,
        "notag.npz": {k: v for k, v in good.items() if k != "format"},
        "other.npz": {**good, "format": np.array("something-else")},
        "version.npz": {**good, "version": np.array(7)},
        "notris.npz": {k: v for k, v in good.items() if k != "tris"},
        "index.npz": {**good, "tris": np.where(mesh.tris == 0, mesh.n_nodes, mesh.tris)},
        "shape.npz": {**good, "nodes": mesh.nodes[:, :1]},
        "outside.npz": {**good, "nodes": mesh.nodes * 1.5},
        "nan.npz": {**good, "nodes": np.where(mesh.nodes == 0, np.nan, mesh.nodes)},
        "floattris.npz": {**good, "tris": mesh.tris.astype(float)},
        "flat.npz": {**good, "tris": np.array([[0, 0, 1]])},
    }
    for name, arrays in cases.items():
        p = tmp_path / name
        if arrays is None:
            p.write_text("not an archive\n")
        else:
            with open(p, "wb") as f:
                np.savez(f, **arrays)
        yield name, p


def test_a_bad_mesh_file_is_an_input_error_naming_it(tmp_path, capsys):
    """Every defect is an InputError naming the file; ``run --fe-mesh BAD`` exits 2 with that
    file in its one error line, before any output is touched."""
    for name, p in _bad_files(tmp_path):
        with pytest.raises(InputError) as exc:
            read_fe_mesh(p)
        assert exc.value.file == name, name
    rc, _out, err = _cli(capsys, "run", FLYING, "--air-bearing", "fe", "--fe-mesh",
                         tmp_path / "index.npz", "--out", tmp_path / "out", "--tf", "1e-7",
                         "--quiet")
    assert rc == 2 and "index.npz" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1
    assert not (tmp_path / "out").exists()
    rc, _out, err = _cli(capsys, "run", FLYING, "--air-bearing", "fe", "--fe-mesh",
                         tmp_path / "missing.npz", "--out", tmp_path / "out", "--quiet")
    assert rc == 2 and "missing.npz" in err


def test_fe_mesh_at_the_deck_attitude_refines_where_the_clearance_is_smallest(deck_mesh):
    """The forward criterion follows the film: the adapted mesh has more nodes than the
    start, and it is refined most at the deck's minimum clearance (the trailing-pad point of
    the reference run's first fhhist.dat row): elements there are several times smaller,
    while the leading third of the slider, where the film is thick, changes far less."""
    start = _coarse_model().bearing.mesh
    a = read_fe_mesh(deck_mesh)
    new = M.FEMesh(a.nodes, a.tris, a.lines, a.yl)
    assert new.n_nodes > 1.3 * start.n_nodes
    row = np.loadtxt(FLYING_RUN / "fhhist.dat", max_rows=1)
    from cml_dluls.case import read_case
    xl = float(read_case(FLYING).deck.problem.xl)
    xmin = np.array([row[6], row[7]]) / xl            # minimum clearance, units of L
    assert xmin[0] > 0.9                              # at the trailing edge

    def mean_area(m, where):
        return m.areas[where(m.centroids)].mean()

    near = lambda c: np.linalg.norm(c - xmin, axis=1) < 0.03
    lead = lambda c: c[:, 0] < 1 / 3
    shrink_near = mean_area(new, near) / mean_area(start, near)
    shrink_lead = mean_area(new, lead) / mean_area(start, lead)
    assert shrink_near < 0.25
    assert shrink_near < 0.25 * shrink_lead


def test_run_uses_the_mesh_file(deck_mesh, tmp_path, capsys):
    """``run --air-bearing fe --fe-mesh FILE`` flies on the file's mesh: the run's FE film
    has the file's node count (its report), and two steps run; ``steady`` takes the file as
    its --fe-mesh too."""
    n = read_fe_mesh(deck_mesh).n_nodes
    rc, _out, err = _cli(capsys, "run", FLYING, "--air-bearing", "fe", "--fe-mesh", deck_mesh,
                         "--out", tmp_path, "--tf", "2e-7")
    assert rc == 0, err
    assert f"FE film: {n} nodes" in err
    assert "done: 2 steps" in err
    rows = np.loadtxt(tmp_path / "fhhist.dat")
    assert rows.shape[0] == 3 and np.isfinite(rows).all()
    args = build_parser(("steady",)).parse_args(["steady", str(FLYING), "--air-bearing", "fe",
                                                 "--fe-mesh", str(deck_mesh)])
    assert args.fe_mesh == deck_mesh


def test_a_mesh_of_another_slider_is_refused(tmp_path, capsys):
    """A mesh whose width W/L is not the deck's slider's: exit 2 naming --fe-mesh."""
    mesh = M.rectangle_mesh(0.5, 0.1)
    p = write_fe_mesh(tmp_path / "rect.npz", mesh.nodes, mesh.tris, mesh.lines, 0.5)
    rc, _out, err = _cli(capsys, "run", FLYING, "--air-bearing", "fe", "--fe-mesh", p,
                         "--out", tmp_path / "out", "--tf", "1e-7", "--quiet")
    assert rc == 2 and "--fe-mesh" in err and "width" in err


def test_from_run_takes_the_attitude_of_the_nearest_fhhist_row(tmp_path, capsys):
    """``--from-run OUT --times T``: the stage flies at the attitude of the fhhist.dat row
    nearest to T (its FH and pitch as the stage reports them); a budget below the start
    mesh makes it one solve without refinement."""
    ref = np.loadtxt(FLYING_RUN / "fhhist.dat")
    k = int(np.argmin(np.abs(ref[:, 0] - 1.04e-4)))
    rc, out, err = _cli(capsys, "fe-mesh", FLYING, "--from-run", FLYING_RUN, "--times",
                        "1.04e-4", "--fe-mesh", COARSE, "--max-nodes", "100", "--save",
                        tmp_path / "m.npz")
    assert rc == 0, err
    head = out.splitlines()[0]
    assert f"t = {ref[k, 0]:.6g} s" in head
    fh = float(head.split("FH ")[1].split()[0])
    pitch = float(head.split("pitch ")[1].split()[0])
    assert fh == pytest.approx(ref[k, 1] * 1e9, abs=1e-4)
    assert pitch == pytest.approx(ref[k, 2] * 1e6, abs=1e-4)
    solves = [ln.split() for ln in out.splitlines() if ln.strip().startswith("nodes")]
    assert len(solves) == 1
    assert read_fe_mesh(tmp_path / "m.npz").n_nodes == int(solves[0][1])


def test_fe_mesh_input_errors_exit_2_naming_the_option_or_file(tmp_path, capsys):
    """A time outside the run, a missing fhhist.dat, bad numbers, options that need each
    other, a budget count that fits no stage count, a save name without .npz: one error
    line, exit 2, nothing written."""
    save = tmp_path / "m.npz"
    last = float(np.loadtxt(FLYING_RUN / "fhhist.dat")[-1, 0])
    cases = [
        (["--from-run", FLYING_RUN, "--times", f"{2 * last:g}"], "fhhist.dat"),
        (["--from-run", FLYING_RUN, "--times=-1e-3"], "outside the run"),
        (["--from-run", tmp_path, "--times", "0"], "fhhist.dat"),
        (["--from-run", FLYING_RUN, "--times", "1e-5,abc"], "--times"),
        (["--times", "1e-5"], "--from-run"),
        (["--from-run", FLYING_RUN], "--times"),
        (["--at", "deck", "--max-nodes", "3000,x"], "--max-nodes"),
        (["--at", "deck", "--max-nodes", "3000,4000"], "--max-nodes"),
        ([], "--at"),
        (["--at", "deck", "--fe-mesh", "0.05,0.01"], "--fe-mesh"),
    ]
    for extra, named in cases:
        rc, _out, err = _cli(capsys, "fe-mesh", FLYING, *extra, "--save", save)
        assert rc == 2, (extra, err)
        assert named in err and "Traceback" not in err, (extra, err)
        assert len(err.strip().splitlines()) == 1, (extra, err)
    rc, _out, err = _cli(capsys, "fe-mesh", FLYING, "--at", "deck", "--save", tmp_path / "m.pkl")
    assert rc == 2 and "--save" in err
    assert not save.exists()


def test_at_steady_is_the_fe_balance_on_the_start_mesh(tmp_path, capsys):
    """``--at steady``: the stage flies at the deck's steady balance on the FE film of the
    mesh it starts from, the answer of ``steady DIR --air-bearing fe --fe-mesh`` on the same
    mesh (fly height at the trailing-edge centre and pitch as that command reports them)."""
    from cml_dluls.api import steady
    st = steady(FLYING, air_bearing="fe", fe_mesh=M.MeshOptions(edge_h=0.02, h_max=0.08))
    rc, out, err = _cli(capsys, "fe-mesh", FLYING, "--at", "steady", "--fe-mesh", COARSE,
                        "--max-nodes", "100", "--save", tmp_path / "m.npz")
    assert rc == 0, err
    head = out.splitlines()[0]
    assert "(steady)" in head
    assert float(head.split("FH ")[1].split()[0]) == pytest.approx(st.fh_tec_m * 1e9, abs=2e-4)
    assert float(head.split("pitch ")[1].split()[0]) == pytest.approx(st.pitch_rad * 1e6,
                                                                      abs=2e-4)
