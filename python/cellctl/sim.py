"""Closed-loop experiments on the simulated cell: the paper's hammer, free, offset, stiff-wall;
the contact benchmark's cell and the chain its plant is configured with."""

import json

from ._native import Result, contact_chain_json, contact_trial, experiment, sweep

__all__ = ["experiment", "sweep", "Result", "contact_trial", "contact_chain"]


def contact_chain(link="stream-1khz", stiffness=1e5, cad_error_mm=0.0, base_error_mm=(0.0, 0.0, 0.0),
                  payload_mass_kg=None, bellows=None, config=None):
    """The contact cell's chain along the tool axis (world z up, SI units) as the plant's
    configuration describes it — ``tool_mass_kg``, ``part_mass_kg``, ``block_mass_kg``, the
    sensor's, the grasp's and the block mount's stiffness and damping, ``stroke_m`` (``None`` for
    a rigid grasp), ``tool_length_m``, ``part_height_m``, ``block_top_m``, ``robot_base_z_m``,
    ``start_tcp_z_m``, ``physics_dt_s``, ``gravity_m_s2``: what an independent model of the same
    chain is built from. Same arguments as ``contact_trial``."""
    return json.loads(contact_chain_json(link=link, stiffness=stiffness, cad_error_mm=cad_error_mm,
                                         base_error_mm=tuple(base_error_mm),
                                         payload_mass_kg=payload_mass_kg, bellows=bellows,
                                         config=config))
