"""The plant against a second physics engine: the contact chain rebuilt in MuJoCo and driven by the
flange motion the rapier plant recorded.

Each case runs one contact trial on the rapier plant (the closed loop, the link, the controller),
records it, and replays the recorded flange height in a MuJoCo model of the same chain built here
from the plant's configuration (``cellctl.sim.contact_chain``): the flange as a kinematic slide,
the sensor and the grasp (the bellows, or the rigid suction grasp) as fixed tendons with stiffness
and damping, the bellows' stroke as the grasp tendon's limit, the part and the block as boxes that
touch through MuJoCo's own contact, the block on a sprung slide joint. Given the same flange motion
the two engines must carry the same load through the sensor: the peak contact force, the time of
first touch, the force held at the end, the bellows' largest compression.

Nothing here is the plant's code: the springs, the stop and the contact are MuJoCo's; the only
inputs are the chain's configuration and the flange's recorded height. The loop's reaction is in
the recorded motion, so the fault verdict is not compared here (the lumped reference in
``crates/lab/tests/plant_reference.rs`` runs the loop itself).

MuJoCo (``mujoco-core`` on PyPI) needs Python >= 3.11; on older interpreters the module is skipped.
"""

import os
import sys

import numpy as np
import pytest

if sys.version_info < (3, 11):  # pragma: no cover - depends on the interpreter
    pytest.skip("MuJoCo 4 needs Python >= 3.11", allow_module_level=True)

import mujoco  # noqa: E402  (installed by requirements-test.txt on Python >= 3.11)

from cellctl import sim  # noqa: E402
from cellctl.log import messages  # noqa: E402

# MuJoCo's step and its constraints' time constant: 10 µs steps, contacts and the stop at 2 steps
# (MuJoCo's smallest safe time constant), which makes them 10⁷–10⁸ N/m for these masses, stiff
# against every block but 10⁶ N/m, where they add about 1 % compliance.
STEP_S = 1e-5
TIME_CONSTANT_S = 2e-5
# The contact force that counts as touching, in both engines (N), after both signals are averaged
# over the same 5 ms window: the replay knows the flange only at the loop's 1 kHz, so the sensor's
# own ringing (850 Hz on its spring with the gripper) at a change of flange speed is not comparable
# between the engines; the contact's forces, slower than that, are.
TOUCH_N = 0.5
WINDOW = 5
# Samples (ms) a contact force stays above TOUCH_N for a touch.
HOLD = 20


def model(c):
    zf0 = c["start_tcp_z_m"] + c["tool_length_m"]
    h = c["part_height_m"]
    stiff = f'solref="{TIME_CONSTANT_S} 1" solimp="0.99 0.99 0.001"'
    limit = ""
    if c["stroke_m"] is not None:
        limit = (f'limited="true" range="-1 {c["stroke_m"]}" solreflimit="{TIME_CONSTANT_S} 1" '
                 'solimplimit="0.99 0.99 0.001"')
    xml = f"""
<mujoco>
  <option timestep="{STEP_S}" gravity="0 0 {-c['gravity_m_s2']}" integrator="Euler"/>
  <worldbody>
    <body name="flange" pos="0 0 {zf0}" gravcomp="1">
      <joint name="flange" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="1e9" diaginertia="1 1 1"/>
    </body>
    <body name="gripper" pos="0 0 {zf0}">
      <joint name="gripper" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{c['tool_mass_kg']}" diaginertia="1e-3 1e-3 1e-3"/>
    </body>
    <body name="part" pos="0 0 {c['start_tcp_z_m']}">
      <joint name="part" type="slide" axis="0 0 1"/>
      <inertial pos="0 0 0" mass="{c['part_mass_kg']}" diaginertia="1e-4 1e-4 1e-4"/>
      <geom type="box" size="0.02 0.02 {h / 2}" pos="0 0 {-h / 2}" condim="1" contype="1"
            conaffinity="0" {stiff}/>
    </body>
    <body name="block" pos="0 0 {c['block_top_m']}" gravcomp="1">
      <joint name="block" type="slide" axis="0 0 1" stiffness="{c['block_stiffness_n_per_m']}"
             damping="{c['block_damping_n_s_per_m']}"/>
      <inertial pos="0 0 -0.01" mass="{c['block_mass_kg']}" diaginertia="1e-3 1e-3 1e-3"/>
      <geom type="box" size="0.05 0.05 0.01" pos="0 0 -0.01" condim="1" contype="0"
            conaffinity="1" {stiff}/>
    </body>
  </worldbody>
  <tendon>
    <fixed name="sensor" stiffness="{c['sensor_stiffness_n_per_m']}"
           damping="{c['sensor_damping_n_s_per_m']}" springlength="0">
      <joint joint="gripper" coef="1"/><joint joint="flange" coef="-1"/>
    </fixed>
    <fixed name="grasp" stiffness="{c['grasp_stiffness_n_per_m']}"
           damping="{c['grasp_damping_n_s_per_m']}" springlength="0" {limit}>
      <joint joint="part" coef="1"/><joint joint="gripper" coef="-1"/>
    </fixed>
  </tendon>
</mujoco>"""
    return mujoco.MjModel.from_xml_string(xml)


def recorded(path):
    """The run's measured TCP (robot frame, 1 kHz; x, y, z) and the sensor's raw Fz (every
    sample)."""
    t_tcp, xyz, t_raw, fz = [], [], [], []
    for topic, t_ns, b in messages(path, topics=["/tcp/measured", "/wrench/raw"]):
        if topic == "/tcp/measured":
            t_tcp.append(t_ns * 1e-9)
            p = b["pose"]["position"]
            xyz.append((p["x"], p["y"], p["z"]))
        else:
            for off, f in zip(b["t_offset_ns"], b["fz"]):
                t_raw.append((b["t0_ns"] + off) * 1e-9)
                fz.append(f)
    return np.array(t_tcp), np.array(xyz), np.array(t_raw), np.array(fz)


def replay(c, t, z_tcp):
    """MuJoCo driven by the flange height at the times ``t``, linear in between: the sensor's
    load (spring + damper, N, the gripper held up positive), the bellows' compression (m) and the
    block's deflection (m, down) at each time."""
    m = model(c)
    d = mujoco.MjData(m)
    adr = {n: (m.jnt_qposadr[m.joint(n).id], m.jnt_dofadr[m.joint(n).id])
           for n in ("flange", "gripper", "part", "block")}
    zf0 = c["start_tcp_z_m"] + c["tool_length_m"]
    flange = z_tcp + c["robot_base_z_m"] + c["tool_length_m"] - zf0
    ks, cs = c["sensor_stiffness_n_per_m"], c["sensor_damping_n_s_per_m"]
    load, compression, deflection = (np.zeros(len(t)) for _ in range(3))
    qf, vf = adr["flange"]
    qg, vg = adr["gripper"]
    for i in range(1, len(t)):
        dt = t[i] - t[i - 1]
        v = (flange[i] - flange[i - 1]) / dt
        d.qpos[qf] = flange[i - 1]
        d.qvel[vf] = v
        mujoco.mj_step(m, d, nstep=max(1, int(round(dt / STEP_S))))
        d.qpos[qf] = flange[i]
        load[i] = ks * (d.qpos[qf] - d.qpos[qg]) + cs * (v - d.qvel[vg])
        compression[i] = d.qpos[adr["part"][0]] - d.qpos[qg]
        deflection[i] = -d.qpos[adr["block"][0]]
    load[0] = load[1]
    return load, compression, deflection


def smooth(x):
    """The trailing mean over ``WINDOW`` samples."""
    c = np.cumsum(np.concatenate([[0.0], x]))
    out = np.empty_like(x)
    out[WINDOW - 1:] = (c[WINDOW:] - c[:-WINDOW]) / WINDOW
    out[:WINDOW - 1] = x[:WINDOW - 1]
    return out


def first_touch(force, valid):
    """The first sample from which the force stays above ``TOUCH_N`` for ``HOLD`` samples (a
    contact, not the gripper's inertial load at a change of speed, which lasts a few ms)."""
    above = valid & (force > TOUCH_N)
    run = np.convolve(above.astype(int), np.ones(HOLD, dtype=int), "full")[HOLD - 1:]
    i = int(np.argmax(run >= HOLD))
    return i, bool(run[i] >= HOLD)


def compare(tmp_path, **trial):
    chain_args = {k: trial[k] for k in ("link", "stiffness", "cad_error_mm", "base_error_mm",
                                         "payload_mass_kg", "bellows", "config") if k in trial}
    c = sim.contact_chain(**chain_args)
    log = tmp_path / "run.mcap"
    r = sim.contact_trial(record=str(log), **trial)
    t, xyz, t_raw, fz_raw = recorded(log)
    load, compression, deflection = replay(c, t, xyz[:, 2])
    # The plant's reading at the same instants; its bias from the stretch before any contact,
    # where both engines carry the same weight and the same inertial loads.
    fz = fz_raw[np.clip(np.searchsorted(t_raw, t), 0, len(t_raw) - 1)]
    weight = (c["tool_mass_kg"] + c["part_mass_kg"]) * c["gravity_m_s2"]
    contact_mj = smooth(weight - load)
    # Compared where the tool moves along its axis only: the chain here is one-dimensional, and a
    # sideways transfer swings the rapier plant's gripper and part in ways it leaves out. From
    # 0.2 s after the last sideways motion (the transfer; the loop corrects along z only).
    lateral = np.hypot(np.diff(xyz[:, 0]), np.diff(xyz[:, 1])) / np.diff(t)
    moving = np.nonzero(lateral > 1e-3)[0]
    axial_from = t[moving[-1] + 1] + 0.2 if len(moving) else 0.5
    settled = t > max(0.5, axial_from)
    touch_i, touched = first_touch(contact_mj, settled)
    stop_i = touch_i if touched else len(t)
    before = settled & (np.arange(len(t)) < stop_i - 50)
    if before.sum() < 100:
        before = (t > 0.5) & (np.arange(len(t)) < stop_i - 50)
    bias = float(np.median(fz[before] - load[before]))
    contact_plant = smooth(weight - (fz - bias))
    touch_p, touched_p = first_touch(contact_plant, settled)
    end = t > t[-1] - 0.3
    after = np.arange(len(t)) >= (touch_i - 20 if touched else 0)
    out = {
        "bias_n": bias,
        "peak_plant_n": float(contact_plant[settled & after].max()),
        "peak_mujoco_n": float(contact_mj[settled & after].max()),
        "touch_plant_s": float(t[touch_p]) if touched_p else None,
        "touch_mujoco_s": float(t[touch_i]) if touched else None,
        "held_plant_n": float(np.mean(contact_plant[end])),
        "held_mujoco_n": float(np.mean(contact_mj[end])),
        "held_block_n": float(np.mean(deflection[end])) * c["block_stiffness_n_per_m"],
        "compression_plant_mm": r["max_bellows_compression_mm"],
        "compression_mujoco_mm": float(compression.max()) * 1e3 if c["stroke_m"] else None,
        "stroke_mm": c["stroke_m"] * 1e3 if c["stroke_m"] else None,
        "faults": r["faults"],
    }
    return out


# Links whose 1 kHz flange samples resolve the flange's motion: the streaming links. On `hses-step`
# (move-and-wait trapezoids) and `slow-150ms` (a 150 ms command hold) the flange's speed changes
# within a sample in ways a replay through the samples does not reproduce, so the transients (the
# peak, the first touch) are printed there but only the held force and the compression compared.
STREAMING = ("stream-1khz", "rt-4ms")
# Cells whose peak differs today (docs/plant.md): the plant's ~90 Hz swing of its reading on the
# 10³ N/m block with the bellows, which the lumped reference sees too. The test fails when one of
# them agrees, so the list stays true.
KNOWN = {
    "stream-1khz k=1000 cad+0 mm bellows",
    "stream-1khz k=1000 cad+15 mm bellows",
    # The surface 5 mm above the band, met on the transfer at up to 100 mm/s and stopped on by the
    # collision detector: the compression agrees to the micrometre, the plant's filtered reading
    # peaks 23-32 % above what MuJoCo carries for the same flange motion (6.4-6.8 N against
    # 5.1-5.2 N) in the stop, where the flange reverses to the measured pose within a sample.
    "stream-1khz k=10000 cad+15 mm bellows",
    "stream-1khz k=100000 cad+15 mm bellows",
    "stream-1khz k=1e+06 cad+15 mm bellows",
}
# A rigid tool hitting the soft blocks at the transfer's full 100 mm/s and stopped by the collision
# detector (measured 2026-12-23): 10³ N/m plant 7.46 N, MuJoCo 8.48 N, first touch (0.5 N held for
# 20 ms) 4.102 s against 4.138 s; 10⁴ N/m plant 11.7 N, MuJoCo 9.5 N. The held forces agree within
# 1 %. The same impacts on rt-4ms and the stiffer blocks agree.
KNOWN_TOUCH = {
    "stream-1khz k=1000 cad+15 mm rigid",
    "stream-1khz k=10000 cad+15 mm rigid",
}


def check(o, name, transients=True):
    line = name + ": " + ", ".join(f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
                                   for k, v in o.items())
    print(line)
    why = []
    bottomed = o["stroke_mm"] is not None and o["compression_mujoco_mm"] > o["stroke_mm"] - 0.05
    tol = 0.15 if bottomed or o["faults"] else 0.10
    if transients:
        if abs(o["peak_plant_n"] - o["peak_mujoco_n"]) > max(tol * o["peak_mujoco_n"], 0.25):
            why.append(f"peak off by more than {tol:.0%}")
        if (o["touch_plant_s"] is None) != (o["touch_mujoco_s"] is None):
            why.append("only one engine touched")
        elif (o["touch_plant_s"] is not None
              and abs(o["touch_plant_s"] - o["touch_mujoco_s"]) > 0.010):
            why.append("first touch more than 10 ms apart")
    # A contact held at rest: the force the chain carries, which no impact transient blurs.
    if not o["faults"] and o["held_mujoco_n"] > 1.0:
        if abs(o["held_plant_n"] - o["held_mujoco_n"]) > 0.02 * o["held_mujoco_n"]:
            why.append("held force off by more than 2 %")
    if o["compression_plant_mm"] is not None:
        if abs(o["compression_plant_mm"] - o["compression_mujoco_mm"]) > 0.1:
            why.append("bellows compression more than 0.1 mm apart")
    return line, why


LINKS = ["stream-1khz", "rt-4ms", "hses-step", "slow-150ms"]
STIFFNESSES = (1e3, 1e4, 1e5, 1e6)
# The whole grid on every link with CELLCTL_MUJOCO_FULL=1 (about 10 minutes here); by default every
# stiffness on `stream-1khz` and the softest and stiffest on the other links (about 6).
FULL = os.environ.get("CELLCTL_MUJOCO_FULL") == "1"


@pytest.mark.parametrize("link", LINKS)
def test_the_plant_carries_the_load_mujoco_computes_for_the_same_flange_motion(tmp_path, link):
    failures, agree_now = [], []
    for k in STIFFNESSES if link == "stream-1khz" or FULL else (1e3, 1e6):
        for cad_error_mm in (0.0, 15.0):
            for bellows in (True, False):
                trial = dict(link=link, stiffness=k, cad_error_mm=cad_error_mm, bellows=bellows)
                if not bellows and cad_error_mm == 0.0:
                    # A rigid tool meets a surface at the CAD height at the guarded speed only
                    # just inside the band (as in the lumped reference's grid).
                    trial["cad_error_mm"] = 5.0 - 0.05
                if not bellows and cad_error_mm > 10.0:
                    # A rigid tool's transfer near the band would crawl (its speed set by the
                    # stiffest block with nothing in series): met at the transfer's full speed.
                    trial["config"] = "collision.above_band_mm = 0.0\n"
                name = f"{link} k={k:g} cad+{cad_error_mm:g} mm {'bellows' if bellows else 'rigid'}"
                line, why = check(compare(tmp_path, **trial), name, link in STREAMING)
                if name in KNOWN or name in KNOWN_TOUCH:
                    if not why:
                        agree_now.append(name)
                    tolerated = ("peak off", "first touch") if name in KNOWN_TOUCH else ("peak off",)
                    why = [w for w in why if not w.startswith(tolerated)]
                if why:
                    failures.append(f"{line}: {', '.join(why)}")
    assert not failures, "\n".join(failures)
    assert not agree_now, f"these cells agree now; take them off KNOWN: {agree_now}"


def test_trial_38_is_caught_before_the_stroke_in_both_engines(tmp_path):
    """Trial 38's surface, 8 mm above its band, met on the transfer: the detector declares it and
    the robot stops and complies; both engines carry the same compression, well inside the stroke
    (before detection on the transfer, both had the bellows bottomed and the force limit latched)."""
    config = "approach.uncertainty_mm = 4.98\napproach.max_excess_n = 2.49\n"
    o = compare(tmp_path, link="rt-4ms", stiffness=1.46e5, cad_error_mm=13.15,
                base_error_mm=(0.0, 0.0, -1.24), delay_scale=1.41, payload_mass_kg=0.025,
                config=config, bellows=True)
    line, why = check(o, "trial 38")
    assert not why, f"{line}: {', '.join(why)}"
    assert o["compression_mujoco_mm"] < o["stroke_mm"] - 3.0, line
    assert not o["faults"], line
