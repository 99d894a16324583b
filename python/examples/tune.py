"""Gain sweep: a heat map of overshoot and settling time over (K_P, K_I) for fuzzy-PI on the hammer.

    pip install ./python matplotlib && python python/examples/tune.py [OUT_DIR]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cellctl import sim  # noqa: E402


def main(out):
    os.makedirs(out, exist_ok=True)
    kps = np.geomspace(0.01, 0.4, 6)
    kis = np.geomspace(0.02, 0.8, 6)
    specs = [{"scenario": "hammer", "controller": "fuzzy-pi", "kp": kp, "ki": ki} for kp in kps for ki in kis]
    results = sim.sweep(specs)  # in parallel, in Rust
    overshoot = np.array([r.overshoot_pct if r.overshoot_pct is not None else np.nan for r in results])
    settling = np.array([r.settling_time_s if r.settling_time_s is not None else np.nan for r in results])
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.5))
    for ax, data, label in [(axs[0], overshoot, "overshoot [%]"), (axs[1], settling, "settling time [s]")]:
        m = ax.pcolormesh(kis, kps, data.reshape(len(kps), len(kis)), shading="nearest")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("K_I [1/N]")
        ax.set_ylabel("K_P [1/N]")
        fig.colorbar(m, ax=ax, label=label)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "tune.png"), dpi=120)
    print("wrote", os.path.join(out, "tune.png"))


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/python")
