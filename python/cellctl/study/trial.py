"""The unit of work: one simulated contact run of the benchmark cell with a trial's inputs.

A trial's inputs are a flat dict. The names this trial knows:

=====================  ==================================================================
``controller``         ``fuzzy-pi`` or ``pi``
``link``               the robot link profile (``stream-1khz``, ``rt-4ms``, ``hses-step``,
                       ``slow-150ms``)
``delay_scale``        the link's real transport delay over the profile's (the approach
                       speed stays planned for the profile's)
``stiffness_n_per_m``  the contact surface's stiffness
``cad_error_mm``       how much higher the contact surface is than the CAD says
``base_error_{x,y,z}_mm``  the robot base's calibration error (so every part pose's error)
``payload_mass_kg``    the held cup's real mass (the loop compensates the CAD's)
``sensor_noise_n``     the F/T sensor's force noise (standard deviation)
``sensor_bias_{x,y,z}_n``  the F/T sensor's force bias
``config.<key>``       any loop configuration key in TOML's dotted form, e.g.
                       ``config.controller.fuzzy_pi.force.kp``, ``config.approach.uncertainty_mm``
``seed``               the sensor noise's seed (drawn per trial by the study)
``plant``              the plant that judges the trial: ``full`` (rapier, the default),
                       ``fast`` (the contact chain along the tool axis, validated against the
                       full plant on the benchmark's cells; docs/plant.md) or ``auto`` (fast
                       on the streaming links, full on ``hses-step``, where the fast plant is
                       not validated for studies); the row's ``judged_by`` says which
=====================  ==================================================================
"""

from __future__ import annotations

import json
import math
from typing import Any, Dict

from .._native import contact_trial as _contact_trial

KNOWN = (
    "controller", "link", "delay_scale", "stiffness_n_per_m", "cad_error_mm",
    "base_error_x_mm", "base_error_y_mm", "base_error_z_mm", "payload_mass_kg", "sensor_noise_n",
    "sensor_bias_x_n", "sensor_bias_y_n", "sensor_bias_z_n", "seed", "plant",
)


def _toml_value(key: str, v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        if isinstance(v, float) and not math.isfinite(v):
            raise ValueError(f"{key}={v!r}: expected a finite number")
        return repr(v)
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    raise ValueError(f"{key}={v!r}: expected a number, a boolean or a string")


def native_args(inputs: Dict[str, Any]) -> Dict[str, Any]:
    """The keyword arguments of the native ``contact_trial`` for a trial's inputs; an unknown
    name is a ``ValueError`` naming it."""
    unknown = [k for k in inputs if k not in KNOWN and not k.startswith("config.")]
    if unknown:
        raise ValueError(
            f"unknown trial input(s) {unknown}: expected {', '.join(KNOWN)} or config.<key>"
        )
    g = inputs.get
    args: Dict[str, Any] = {
        "controller": g("controller", "fuzzy-pi"),
        "link": g("link", "stream-1khz"),
        "stiffness": float(g("stiffness_n_per_m", 1e5)),
        "cad_error_mm": float(g("cad_error_mm", 0.0)),
        "base_error_mm": tuple(float(g(f"base_error_{a}_mm", 0.0)) for a in "xyz"),
        "delay_scale": g("delay_scale"),
        "payload_mass_kg": g("payload_mass_kg"),
        "sensor_noise_n": g("sensor_noise_n"),
        "seed": int(g("seed", 1)),
        "plant": g("plant", "full"),
    }
    if any(f"sensor_bias_{a}_n" in inputs for a in "xyz"):
        # The sensor's default bias on the axes not given.
        default = (0.15, -0.08, 0.3)
        args["sensor_bias_n"] = tuple(
            float(g(f"sensor_bias_{a}_n", d)) for a, d in zip("xyz", default)
        )
    if args["plant"] == "fast" and args["link"] == "hses-step":
        # Validated on every benchmark cell, but over 200 study trials the hses-step ones differed.
        raise ValueError(
            "plant='fast' with link='hses-step': the fast plant is not validated for studies on "
            "move-and-wait links (over 200 study trials, 4 hses-step trials differed from the full "
            "plant in the lost-contact verdict and 3 in peak force by more than 10 %; "
            "docs/plant.md); use plant='full' there"
        )
    config = [f"{k[len('config.'):]} = {_toml_value(k, v)}" for k, v in sorted(inputs.items()) if k.startswith("config.")]
    if config:
        args["config"] = "\n".join(config) + "\n"
    return args


def contact_trial(inputs: Dict[str, Any]) -> Dict[str, Any]:
    """Runs one contact trial (the GIL released while it runs) and returns its metrics:
    ``contact``, ``first_touch_s``, ``peak_force_n``, ``bound_n``, ``peak_ratio``, ``settled``,
    ``settling_s``, ``time_to_settled_s``, ``rms_error_n``, ``faults``, ``lost_contact``,
    ``max_bellows_compression_mm`` (``None`` for a rigid tool), ``end`` (why the run ended:
    ``contact-held``, ``collision-held``, ``no-contact``, ``fault``, …), ``collision`` (the reaction
    to an unexpected contact on the transfer, ``comply`` or ``stop``, else ``None``),
    ``transfer_peak_residual_n`` (the largest force on the transfer beyond what the motion
    explains), ``plant`` (which plant judged it, unless it is an input; ``judged_by`` for
    ``plant="auto"``), ``digest``, ``wall_time_s``."""
    out = _contact_trial(**native_args(inputs))
    if inputs.get("plant") == "auto":
        # Which plant "auto" chose (the native side decides: PlantKind::for_study).
        out["judged_by"] = out.pop("plant")
    # The echo of the inputs is already in the trial's row.
    for k in ("controller", "link", "stiffness_n_per_m", "cad_error_mm"):
        out.pop(k, None)
    if "plant" in inputs:
        out.pop("plant", None)
    return out


__all__ = ["contact_trial", "native_args", "KNOWN"]
