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
