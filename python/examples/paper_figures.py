"""The paper's Figs. 8 and 9 (fuzzy-PI and PI on the hammer) and the control surface, with matplotlib.

    pip install ./python matplotlib && python python/examples/paper_figures.py [OUT_DIR]
"""

import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from cellctl import fuzzy, sim  # noqa: E402

AXES = ["Fx [N]", "Fy [N]", "Fz [N]", "Mx [N·m]", "My [N·m]", "Mz [N·m]"]


def figure(result, path):
    fig, axs = plt.subplots(3, 2, figsize=(10, 8), sharex=True)
    for i, ax in enumerate(axs.T.flat):
        ax.plot(result.t, result.wrench[:, i], lw=1)
        if i == 2:
            ax.axhline(result.setpoint[2], color="k", ls="--", lw=1, label="setpoint")
            ax.legend()
        ax.set_ylabel(AXES[i])
    for ax in axs[-1]:
        ax.set_xlabel("time [s]")
    fig.suptitle(f"{result.controller} on the hammer: peak {result.peak_force_n:.2f} N")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def main(out):
    os.makedirs(out, exist_ok=True)
    for controller, name in [("fuzzy-pi", "fig8_fuzzy_pi.png"), ("pi", "fig9_pi.png")]:
        figure(sim.experiment("hammer", controller), os.path.join(out, name))
    e, de, du = fuzzy.surface(grid=41)
    fig, ax = plt.subplots(figsize=(6, 5))
    m = ax.pcolormesh(e, de, du, cmap="RdBu_r", vmin=-1, vmax=1, shading="nearest")
    fig.colorbar(m, label="Δu (normalised)")
    ax.set_xlabel("e (normalised)")
    ax.set_ylabel("de (normalised)")
    ax.set_title("Table I, singleton")
    fig.savefig(os.path.join(out, "surface.png"), dpi=120)
    print("wrote", out)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "out/python")
