"""Issue 9 acceptance 1: BEM flat punch and Hertz against the analytic solutions, and the
force error against the radius of effect beside the dissertation's Fig. 3.5 values.

Run: python benchmarks/bench_fe_bem.py
"""
import time

import numpy as np

from cml_dluls.contact import bem

E_STAR = 1.0e11


def main():
    a, delta = 1.0e-5, 1.0e-8
    print("Flat punch (rigid, radius a), p(r) = F/(2 pi a sqrt(a^2-r^2)), F = 2 E* a delta")
    print(f"{'n/a':>5} {'elements':>9} {'F err %':>9} {'max p err % (r<0.8a)':>22} {'s':>6}")
    for n in (8, 16, 24):
        t = time.perf_counter()
        g = bem.punch_grid(a, n, E_STAR, margin=1.05)
        X, Y = g.centres
        r = np.hypot(X, Y)
        sol = bem.solve_contact(g, np.where(r < a, delta, -1.0))
        f = bem.flat_punch_force(a, delta, E_STAR)
        m = r < 0.8 * a
        perr = np.abs(sol.p[m] / bem.flat_punch_pressure(r[m], a, f) - 1).max()
        print(f"{n:5d} {int(sol.active.sum()):9d} {100 * (sol.force / f - 1):9.3f} "
              f"{100 * perr:22.3f} {time.perf_counter() - t:6.2f}")
    radius = 1.0e-3
    ah, fh, p0 = bem.hertz(radius, delta, E_STAR)
    print("\nHertz (sphere R = 1 mm), F = 4/3 E* R^0.5 delta^1.5")
    print(f"{'n/a':>5} {'elements':>9} {'F err %':>9} {'max |p-pH|/p0 % (r<0.9a)':>25} "
          f"{'a err %':>8} {'iters':>6}")
    for n in (8, 16):
        g = bem.punch_grid(ah, n, E_STAR, margin=1.4)
        X, Y = g.centres
        r = np.hypot(X, Y)
        sol = bem.solve_contact(g, delta - r * r / (2 * radius))
        ph = p0 * np.sqrt(np.clip(1 - (r / ah) ** 2, 0, None))
        perr = np.abs(sol.p - ph)[r < 0.9 * ah].max() / p0
        a_num = np.sqrt(sol.active.sum() * g.dx * g.dy / np.pi)
        print(f"{n:5d} {int(sol.active.sum()):9d} {100 * (sol.force / fh - 1):9.3f} "
              f"{100 * perr:25.3f} {100 * (a_num / ah - 1):8.2f} {sol.iterations:6d}")
    print("\nRadius of effect (flat punch, truncated kernel vs full kernel, same mesh)")
    print("r_e in units of a0 = contact diameter 2a (the reading under which Fig. 3.5 agrees)")
    fig = {0.5: "about 35", 0.8: "under 12"}
    ratios = [0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 1.0]
    err = bem.radius_of_effect_error(a, delta, E_STAR, [2 * q for q in ratios],
                                     n_per_radius=12)
    print(f"{'r_e/a0':>7} {'force err %':>12} {'Fig 3.5 %':>10}")
    for q, e in zip(ratios, err):
        print(f"{q:7.2f} {100 * e:12.2f} {fig.get(q, ''):>10}")


if __name__ == "__main__":
    main()
