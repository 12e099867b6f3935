"""Deterministic bisection of one parameter between a safe and an unsafe value.

:func:`bisect_state` is a pure function of the bracket and of the outcomes known
so far (value -> ``True`` unsafe, ``False`` safe, ``None`` the run failed): it
returns the values still to be run, or the final result.  The study driver calls
it again whenever outcomes arrive, so a resumed study replays the same sequence
of values from the rows it already has.

Rules: ``low`` and ``high`` are run first (both at once).  ``low`` must be safe and
``high`` unsafe; otherwise the bracket is reported as wrong and not searched.  Then
the midpoint of the current safe and unsafe values is run until
``unsafe - safe <= rtol * |unsafe|``.  A failed run (no outcome) ends the search of
that combination with the bracket reached so far, reported in ``note``.
"""
from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["BisectState", "bisect_state"]


@dataclass
class BisectState:
    """Where the bisection of one combination stands."""
    needed: list = field(default_factory=list)   # values to run next (empty when done)
    safe: float | None = None
    unsafe: float | None = None
    tried: list = field(default_factory=list)    # values whose outcome was used, in order
    note: str = ""

    @property
    def done(self) -> bool:
        return not self.needed


def bisect_state(low: float, high: float, rtol: float, outcomes: dict) -> BisectState:
    """The state of the bisection given the outcomes known (see the module docstring)."""
    low, high = float(low), float(high)
    needed = [v for v in (low, high) if v not in outcomes]
    if needed:
        return BisectState(needed=needed)
    st = BisectState(tried=[low, high])
    o_low, o_high = outcomes[low], outcomes[high]
    if o_low is None or o_high is None:
        bad = low if o_low is None else high
        st.note = f"the run at {bad!r} failed: no outcome, the bracket was not searched"
        st.safe = low if o_low is False else None
        st.unsafe = high if o_high is True else None
        return st
    if o_low:
        st.unsafe = low
        st.note = f"wrong bracket: low = {low!r} is already unsafe"
        return st
    if not o_high:
        st.safe = high
        st.note = f"wrong bracket: high = {high!r} is still safe"
        return st
    safe, unsafe = low, high
    while unsafe - safe > rtol * abs(unsafe):
        mid = 0.5 * (safe + unsafe)
        if mid not in outcomes:
            return BisectState(needed=[mid], safe=safe, unsafe=unsafe, tried=st.tried)
        st.tried.append(mid)
        o = outcomes[mid]
        if o is None:
            st.note = f"the run at {mid!r} failed: the search stopped there"
            break
        if o:
            unsafe = mid
        else:
            safe = mid
    st.safe, st.unsafe = safe, unsafe
    return st
