"""Python side of scripts/bench-compare: the wheel's FuzzyPI.run and scikit-fuzzy's
ControlSystem on the same controller and error signal as `cellctl fuzzy bench`.

Prints one JSON line per measurement; writes the wheel's u sequences (singleton and
centroid) so the C++ side can check it computes the same controller.
"""

import json
import math
import sys
import time

import numpy as np

from cellctl.fuzzy import FuzzyPI

KP, KI, KX, DU, UMAX = 0.1, 0.1, 0.5, 0.5, 20.0
LABELS = ["NL", "NM", "NS", "ZR", "PS", "PM", "PL"]
# Table I as printed: rows de = PL down to NL, columns e = NL .. PL.
TABLE = [
    ["NL", "NM", "NS", "ZR", "PM", "PL", "PL"],
    ["NL", "NL", "NM", "ZR", "PM", "PL", "PL"],
    ["NL", "NL", "NS", "ZR", "PS", "PL", "PL"],
    ["NL", "NM", "NS", "ZR", "PS", "PM", "PL"],
    ["NL", "NL", "NS", "ZR", "PS", "PL", "PL"],
    ["NL", "NL", "NM", "ZR", "PM", "PL", "PL"],
    ["NL", "NL", "NM", "ZR", "PS", "PM", "PL"],
]


def signal(n):
    k = np.arange(n) % 1024
    return 12.0 * np.sin(k * 0.377) + 3.0 * np.cos(k * 2.1)


def median_ns(fn, n, repeats=5):
    per = []
    for _ in range(repeats):
        t0 = time.perf_counter_ns()
        fn()
        per.append((time.perf_counter_ns() - t0) / n)
    per.sort()
    return per[len(per) // 2]


def wheel(out_prefix):
    n = 1_000_000
    errors = signal(n)
    ns = median_ns(lambda: FuzzyPI(KP, KI, KX, du_limit=DU, u_limit=UMAX).run(errors), n)
    print(json.dumps({"name": "wheel_FuzzyPI_run", "ns_per_step": round(ns, 2)}))
    for defuzz in ("singleton", "centroid"):
        u = FuzzyPI(KP, KI, KX, defuzz=defuzz, du_limit=DU, u_limit=UMAX).run(signal(5000))
        np.savetxt(f"{out_prefix}-{defuzz}.txt", u, fmt="%.17g")


def skfuzzy_step(out_prefix):
    import skfuzzy as fuzz
    from skfuzzy import control as ctrl

    universe = np.linspace(-1.0, 1.0, 201)
    e = ctrl.Antecedent(universe, "e")
    de = ctrl.Antecedent(universe, "de")
    du = ctrl.Consequent(universe, "du", defuzzify_method="centroid")
    for var in (e, de, du):
        for i, name in enumerate(LABELS):
            c = -1.0 + i / 3.0
            var[name] = fuzz.trimf(universe, [c - 1.0 / 3.0, c, c + 1.0 / 3.0])
    rules = [
        ctrl.Rule(e[LABELS[c]] & de[LABELS[6 - r]], du[TABLE[r][c]])
        for r in range(7)
        for c in range(7)
    ]
    sim = ctrl.ControlSystemSimulation(ctrl.ControlSystem(rules))
    state = {"e_prev": None, "u": 0.0}

    def step(err):
        d = 0.0 if state["e_prev"] is None else err - state["e_prev"]
        sim.input["e"] = min(1.0, max(-1.0, KI * err))
        sim.input["de"] = min(1.0, max(-1.0, KP * d))
        sim.compute()
        y = sim.output.get("du", 0.0)
        inc = min(DU, max(-DU, KX * y))
        state["u"] = min(UMAX, max(-UMAX, state["u"] + inc))
        state["e_prev"] = err
        return state["u"]

    check = signal(300)
    want = np.loadtxt(f"{out_prefix}-centroid.txt")[:300]
    got = np.array([step(x) for x in check])
    n = 2000
    errors = signal(n)

    def run():
        for x in errors:
            step(x)

    ns = median_ns(run, n, repeats=3)
    print(
        json.dumps(
            {
                "name": "scikit_fuzzy_centroid201",
                "ns_per_step": round(ns, 2),
                "max_abs_diff_u": float(np.max(np.abs(got - want))),
            }
        )
    )


if __name__ == "__main__":
    prefix = sys.argv[1]
    wheel(prefix)
    skfuzzy_step(prefix)
