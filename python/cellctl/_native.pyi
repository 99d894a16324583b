"""Type stubs of the Rust extension; see the submodules for the public names."""

from typing import Any, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

class Error(Exception):
    """Base class of cellctl's errors."""

class SimError(Error):
    """A simulated run could not be set up or failed."""

STEP: bool

class PlanError(Error):
    """A cell could not be planned (file, robot, reach, collision)."""

class LogError(Error):
    """A recorded log could not be read."""

class FuzzyPI:
    """The paper's incremental fuzzy-PI: ē = clamp(K_I·e), dē = clamp(K_P·de), Δu = K_X·FLC(ē, dē)."""
    def __init__(self, kp: float, ki: float, kx: float, rules: str = "table1", defuzz: str = "singleton",
                 du_limit: float = 1.0, u_limit: float = 100.0) -> None: ...
    def step(self, error: float) -> float:
        """One period with e = setpoint − measurement; returns u. ValueError on NaN/∞."""
    def reset(self) -> None: ...
    @property
    def output(self) -> float: ...
    def run(self, errors: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """u for every sample of `errors` (equal to stepping one at a time); releases the GIL."""

class PI:
    """Incremental PI baseline: u_k = u_{k−1} + K_P·de_k + K_I·e_k."""
    def __init__(self, kp: float, ki: float, du_limit: float = 1.0, u_limit: float = 100.0) -> None: ...
    def step(self, error: float) -> float: ...
    def reset(self) -> None: ...
    @property
    def output(self) -> float: ...
    def run(self, errors: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]: ...

def surface(grid: int = 21, rules: str = "table1", defuzz: str = "singleton"
            ) -> Tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """(e, de, du) with du[i, j] at de = e_grid[i], e = e_grid[j]."""

class Result:
    """Metrics as attributes, time series as arrays (t, wrench N×6, correction N×6, setpoint)."""
    controller: str
    scenario: str
    stiffness_n_per_m: float
    seed: int
    contact: bool
    peak_force_n: float
    overshoot_pct: Optional[float]
    settling_time_s: Optional[float]
    steady_state_error_n: Optional[float]
    rms_error_n: Optional[float]
    placed: bool
    faults: list
    exit_code: int
    sim_time_s: float
    wall_time_s: float
    digest: str
    t: npt.NDArray[np.float64]
    wrench: npt.NDArray[np.float64]
    correction: npt.NDArray[np.float64]
    setpoint: npt.NDArray[np.float64]
    def metrics(self) -> dict: ...

def experiment(scenario: str, controller: str = "fuzzy-pi", stiffness: Optional[float] = None, seed: int = 1,
               offset_mm: float = -10.0, kp: Optional[float] = None, ki: Optional[float] = None,
               kx: Optional[float] = None, config: Optional[str] = None) -> Result:
    """One closed-loop run through the runtime; same inputs → same digest as the CLI."""

def sweep(specs: Sequence[dict], threads: Optional[int] = None) -> list:
    """Many experiments in parallel in Rust (GIL released); results in input order."""

def contact_trial(controller: str = "fuzzy-pi", link: str = "stream-1khz", stiffness: float = 1e5,
                  cad_error_mm: float = 0.0, base_error_mm: Tuple[float, float, float] = (0.0, 0.0, 0.0),
                  delay_scale: Optional[float] = None, payload_mass_kg: Optional[float] = None,
                  sensor_noise_n: Optional[float] = None,
                  sensor_bias_n: Optional[Tuple[float, float, float]] = None, seed: int = 1,
                  config: Optional[str] = None, plant: str = "full", bellows: Optional[bool] = None,
                  record: Optional[str] = None) -> dict:
    """One cell of the contact benchmark with these uncertain inputs (GIL released): its metrics;
    ``plant``: ``full``, ``fast`` or ``auto`` (fast on the streaming links, full on hses-step);
    ``bellows`` overrides the scenario's tool (True: the bellows, False: a rigid grasp);
    ``record`` writes the run to this MCAP file."""

def contact_chain_json(link: str = "stream-1khz", stiffness: float = 1e5, cad_error_mm: float = 0.0,
                       base_error_mm: Tuple[float, float, float] = (0.0, 0.0, 0.0),
                       payload_mass_kg: Optional[float] = None, bellows: Optional[bool] = None,
                       config: Optional[str] = None) -> str:
    """The contact cell's chain along the tool axis as its plant configuration describes it (JSON)."""

def plan(cell: str, rate_hz: float = 100.0, robot: Optional[str] = None) -> dict: ...
def hp6_fk(q: Sequence[float]) -> Tuple[list, list]: ...
def hp6_ik(position: Sequence[float], quaternion: Sequence[float], seed: Sequence[float] = ...) -> list: ...
def read_log(path: str) -> dict: ...

class RobotError(Error):
    """The robot controller refused a request, did not answer, or sent a bad reply."""

class Client:
    """A blocking HSES client: timeouts, retries for idempotent reads only, replies checked."""
    def __init__(self, host: str, port: int = 10040, file_port: int = 10041, timeout_ms: int = 500,
                 retries: int = 2) -> None: ...
    def status(self) -> dict:
        """{"data1", "data2", "mode", "cycle", "running", "remote", "servo_on", "hold", "alarm", "error"}."""
    def position(self) -> dict:
        """{"xyz_mm": [x, y, z], "rxyz_deg": [rx, ry, rz], "tool", "pulses": [8 ints]} of robot 1."""
    def read_var(self, name: str, count: int = 1) -> Any:
        """A variable by pendant name ("D5", "B0", "R3", "S1", "P2", "M10", "IO2701"); a list if count > 1."""
    def write_var(self, name: str, value: Any) -> None: ...
    def servo(self, on: bool) -> None: ...
    def hold(self, on: bool) -> None: ...
    def reset(self) -> None:
        """Alarm reset and error cancel."""
    def alarms(self) -> list:
        """Current alarms: [{"code", "data", "time", "name"}]."""
    def move_cartesian(self, pose: Sequence[float], speed_mm_s: float = 50.0, joint: bool = False,
                       incremental: bool = False, wait: bool = True, timeout_s: float = 60.0) -> None:
        """Moves the TCP to [x, y, z (mm), rx, ry, rz (deg)] in the base frame."""
    def files(self, pattern: str = "") -> List[str]: ...
    def upload(self, name: str, data: bytes) -> None:
        """Loads a file; returns once the controller accepted (and checked) the last block."""
    def download(self, name: str) -> bytes: ...
    def delete(self, name: str) -> None: ...
    def start(self, job: str, wait: bool = False, timeout_s: float = 600.0) -> None:
        """Selects and starts a job; with wait=True returns when it has finished."""
    def read_io(self, byte: int) -> int: ...
    def write_io(self, byte: int, value: int) -> None: ...
    def stats(self) -> dict:
        """{"sent", "retries", "busy", "stale", "foreign", "malformed"}."""

class EsClient:
    """A client of the NX100's Ethernet Server (TCP): one Keep-Alive session, reopened when the
    server closes it; only reads are sent again after a lost connection."""
    def __init__(self, host: str, port: int = 10080, timeout_ms: int = 2000,
                 keep_alive: int = -1) -> None: ...
    def status(self) -> dict: ...
    def position(self) -> dict: ...
    def servo(self, on: bool) -> None: ...
    def hold(self, on: bool) -> None: ...
    def move_to(self, pose: Sequence[float], speed: float = 50.0, joint: bool = False,
                wait: bool = True) -> None: ...
    def start(self, job: str) -> None: ...
    def read_d(self, index: int) -> int: ...
    def write_d(self, index: int, value: int) -> None: ...

class Emulator:
    """An emulated controller on loopback (free ports) with a point robot or the HP6 model,
    serving HSES and, with ``protocol="es"`` or ``"both"``, the Ethernet Server."""
    def __init__(self, robot: str = "point", servo_on: bool = False, teach: bool = False,
                 remote: bool = True, drop_pct: float = 0.0, duplicate_pct: float = 0.0,
                 time_scale: float = 1.0, seed: int = 1, protocol: str = "hses") -> None: ...
    @property
    def robot_port(self) -> int: ...
    @property
    def file_port(self) -> int: ...
    @property
    def es_port(self) -> Optional[int]: ...
    def es_client(self, timeout_ms: int = 2000, keep_alive: int = -1) -> EsClient: ...
    def client(self, timeout_ms: int = 500, retries: int = 2) -> Client: ...
    def close(self) -> None: ...
    def __enter__(self) -> "Emulator": ...
    def __exit__(self, *args: Any) -> None: ...

class WrenchController:
    """The force loop's 6-axis controller, built from a loop configuration (TOML text as
    ``cellctl --config`` takes; defaults otherwise); ``controller`` overrides its kind."""
    def __init__(self, config: Optional[str] = None, controller: Optional[str] = None) -> None: ...
    def step(self, wrench: Sequence[float]) -> list:
        """Contact wrench [Fx, Fy, Fz, Mx, My, Mz] → correction [x, y, z (mm), rx, ry, rz (deg)]."""
    def reset(self) -> None: ...
