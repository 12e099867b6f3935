"""The numerics profiles: every difference is a named switch in one place."""
import pytest

from cml_dluls.profiles import CORRECTED, LEGACY, ORACLE_CORRECTED, NumericsProfile


def test_corrected_is_default_and_has_every_switch_off():
    assert NumericsProfile() == CORRECTED
    assert not any(getattr(CORRECTED, n) for n in NumericsProfile.switch_names())


def test_legacy_has_every_switch_on():
    assert all(getattr(LEGACY, n) for n in NumericsProfile.switch_names())
    assert set(LEGACY.differences(CORRECTED)) == set(NumericsProfile.switch_names())


def test_oracle_corrected_is_legacy_plus_newmark_fix():
    assert ORACLE_CORRECTED.differences(LEGACY) == ["newmark_drops_acceleration"]


def test_from_name():
    assert NumericsProfile.from_name("legacy") is LEGACY
    with pytest.raises(ValueError):
        NumericsProfile.from_name("fast")


def test_with_switches_flips_named_switches_and_rejects_bad_items():
    from cml_dluls.profiles import CORRECTED
    p = CORRECTED.with_switches(["shear_hardcoded=legacy", "gw_double_scaling=off"])
    assert p.shear_hardcoded and not p.gw_double_scaling
    assert p.differences(CORRECTED) == ["shear_hardcoded"]
    assert p.name == "corrected+shear_hardcoded=legacy,gw_double_scaling=fixed"
    assert CORRECTED.with_switches([]) is CORRECTED
    for bad in ("shear=legacy", "shear_hardcoded", "shear_hardcoded=maybe"):
        with pytest.raises(ValueError, match="bad numerics switch"):
            CORRECTED.with_switches([bad])


def test_cli_switch_option(tmp_path, capsys):
    """`run --switch shear_hardcoded=legacy --switch coupling_fixed_point=legacy` is the
    corrected profile with the oracle build's shear and coupling: it follows
    expected-corrected over the first steps; a bad name exits 2."""
    from conftest import ORACLE
    from cml_dluls.cli import main
    from cml_dluls.compare import compare_dirs
    rc = main(["run", str(ORACLE / "flying"), "--tf", "2e-7", "--out", str(tmp_path),
               "--quiet", "--switch", "shear_hardcoded=legacy",
               "--switch", "coupling_fixed_point=legacy"])
    assert rc == 0
    cmp = compare_dirs(tmp_path, ORACLE / "flying" / "expected-corrected", rtol=1e-3,
                       files=["fhhist.dat", "slider.dat"], until=2e-7)
    assert cmp.ok
    rc = main(["run", str(ORACLE / "flying"), "--tf", "2e-7", "--out", str(tmp_path / "b"),
               "--quiet", "--switch", "no_such_switch=legacy"])
    assert rc == 2
    err = capsys.readouterr().err
    assert "no_such_switch" in err and "shear_hardcoded" in err
    assert not (tmp_path / "b").exists()
