"""Run a scenario and write its summary: the API behind ``monorail-sim run``."""

from __future__ import annotations

import contextlib
import json
import platform
import signal
import sys
import threading
import time
import warnings
from pathlib import Path

import numpy as np

from monorail_sim import __version__
from monorail_sim.folder import locked
from monorail_sim.model import DivergenceError
from monorail_sim.result import RunResult
from monorail_sim.scenario import ScenarioWarning, override, to_data

# Channels summarised in summary.json (min, max, mean, rms) besides the per-tire figures.
SUMMARY_CHANNELS = (
    "car_body/lateral", "car_body/vertical", "car_body/roll", "car_body/yaw",
    "bogie_front/lateral", "bogie_front/roll", "bogie_front/yaw",
    "bogie_rear/lateral", "bogie_rear/roll", "bogie_rear/yaw",
    "car_body/accel_centre/track_y", "car_body/accel_centre/track_z",
    "car_body/accel_front/y", "car_body/accel_rear/y", "speed", "traction_force",
)


def _stats(values: np.ndarray) -> dict[str, float]:
    finite = values[np.isfinite(values)]
    if finite.size == 0:
        return {"min": None, "max": None, "mean": None, "rms": None}
    return {"min": float(finite.min()), "max": float(finite.max()),
            "mean": float(finite.mean()), "rms": float(np.sqrt(np.mean(finite**2)))}


def summarise(result: RunResult) -> dict:
    """The figures of a run: channel statistics and per-tire extremes (SI units)."""
    figures = {name: _stats(result[name]) for name in SUMMARY_CHANNELS if name in result}
    dt = float(np.median(np.diff(result.time))) if result.time.size > 1 else 0.0
    tires = {}
    for name in result.names if result.time.size else ():  # none: it diverged at once
        if name.startswith("tire/") and name.endswith("/normal_force"):
            wheel = name[len("tire/"):-len("/normal_force")]
            contact = result[f"tire/{wheel}/contact"]
            tires[wheel] = {
                "normal_force_min": float(np.nanmin(result[name])),
                "normal_force_max": float(np.nanmax(result[name])),
                "slip_angle_peak": float(np.nanmax(np.abs(result[f"tire/{wheel}/slip_angle"]))),
                "contact_loss_s": float(np.sum(contact < 0.5) * dt),
            }
    return {"channels": figures, "tires": tires}


def scenario_metrics(scenario, result: RunResult, region=None, world=None) -> dict:
    """The metrics of a run (``monorail_sim.metrics``), over the scenario's region.

    ``region`` overrides the scenario's ``metrics.region`` (``straight``, ``transition``,
    ``circular`` or a station range [m]; on the quarter car a road stage or a time window
    [s]). ``world`` is the run's (:class:`~monorail_sim.world.World`), built when omitted.
    """
    from monorail_sim.metrics import compute_metrics
    from monorail_sim.world import World

    if region is None and scenario.metrics is not None:
        region = scenario.metrics.region
    if isinstance(region, list):
        region = tuple(region)
    world = World.build(scenario) if world is None else world
    try:
        return compute_metrics(result, world.guideway, region, **world.metric_params())
    except (KeyError, ValueError) as exc:  # e.g. a run stopped after a sample or two: say why
        return {"error": f"metrics not computed: {exc}"}


def stage_metrics(scenario, result: RunResult, world=None) -> dict:
    """The metrics of every stage of a road (quarter car, Table 5.2-5.4), by stage name."""
    from monorail_sim.world import World

    world = World.build(scenario) if world is None else world
    return {stage: scenario_metrics(scenario, result, stage, world) for stage in world.stages}


def run_scenario(scenario, out: Path | None = None, duration: float | None = None,
                 progress=None, region=None, should_stop=None) -> tuple[RunResult, dict]:
    """Run one scenario (full, reduced or quarter-car model) and write ``summary.json``.

    Parameters
    ----------
    scenario : Scenario
        A validated scenario.
    out : pathlib.Path, optional
        Output folder (created); nothing is written without it.
    duration : float, optional
        Recorded time [s]; default the scenario's. It is checked as the scenario's
        ``duration`` would be (:func:`with_duration`).
    progress : callable, optional
        ``progress(t, t_end)`` during the run.
    region : str or tuple, optional
        Restrict the metrics to ``straight``, ``transition``, ``circular`` or a station
        range (s_start, s_end) [m]; default the scenario's ``metrics.region``.
    should_stop : callable, optional
        Polled ten times a second from a thread of its own; a string it returns (the
        reason) stops the run as a signal would, once set-up and settling are done (a
        worker of a sweep, where signals do not reach the run's thread).

    Returns
    -------
    (RunResult, dict)
        The time series and the summary. A diverged run returns what it computed, with
        ``status: diverged`` and the error message in the summary. A quarter-car summary
        adds ``stage_metrics``: the metrics of each stage of its road.

    Raises
    ------
    ScenarioError
        For a ``duration`` the scenario refuses.
    FolderError
        If ``out`` is a file, cannot be written, or another run is writing into it.
    Exception
        Whatever stopped the run; the summary then says ``failed`` and why.
    """
    wall = time.perf_counter()
    if duration is not None:  # checked as the scenario's own, and recorded in scenario_data
        scenario = with_duration(scenario, duration)
    stop = _StopRequest()
    with _stop_on_signals(stop), _stop_when(should_stop, stop):  # until the summary is written
        if out is None:
            return _run(scenario, None, duration, progress, region, wall, stop)
        with locked(out) as out:
            head = {"scenario": scenario.name, "model": scenario.model}
            # a run that is killed leaves this behind: status running
            _write_summary(out, {**head, "status": "running"})
            try:
                result, summary = _run(scenario, out, duration, progress, region, wall, stop)
            except BaseException as exc:  # an error, or an interrupt outside the loop
                status = "interrupted" if isinstance(exc, KeyboardInterrupt) else "failed"
                _write_summary(out, {**head, "status": status,
                                     "message": f"{type(exc).__name__}: {exc}"})
                raise
            _write_summary(out, summary)
    return result, summary


def _write_summary(out: Path, summary: dict) -> None:
    (out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")


def _run(scenario, out, duration, progress, region, wall, stop) -> tuple[RunResult, dict]:
    from monorail_sim import models
    from monorail_sim.world import World

    world = None
    try:  # set-up (and the full model's settling): a signal raises _Interrupted out of them
        stop.set_up()
        world = World.build(scenario)
        recorders = []
        record = _recorder(scenario, world, out, recorders)  # its imports are set-up's
        model = models.build(scenario, world)
        setup = time.perf_counter() - wall
        stop.sim = model  # from here a signal ends the loop after its step
        try:
            result = model.run(duration=duration, progress=progress, record=record)
        except DivergenceError as exc:
            result = exc.result
        stop.writing()  # from here a signal waits for the writing (0.1 s) to end
        for rec in recorders:
            rec.close(result.status, result.message, result.meta)
        sim_time = float(result.meta.get("time_reached", 0.0))
        controller_report = model.controller.summary()
    except _Interrupted as exc:
        setup = sim_time = 0.0
        controller_report = {}
        result = RunResult(np.empty(0), {}, {}, {"scenario": scenario.name},
                           "interrupted", str(exc))
    wall = time.perf_counter() - wall
    run_wall = result.meta.get("wall_time", wall)
    metrics = (scenario_metrics(scenario, result, region, world) if world is not None
               else {"error": "metrics not computed: nothing was recorded"})
    stages = stage_metrics(scenario, result, world) if world and world.stages else None
    summary = {
        "scenario": scenario.name,
        "scenario_file": str(getattr(scenario, "source_path", "") or ""),
        "scenario_text": getattr(scenario, "source_text", None),
        "scenario_data": to_data(scenario),
        "model": scenario.model,
        "controller": scenario.controller.name,
        "seed": scenario.seed,
        "status": result.status,
        "message": result.message,
        "simulated_time_s": sim_time,
        "wall_time_s": wall,
        "setup_and_settle_s": setup,
        "real_time_factor": sim_time / run_wall if run_wall > 0 else None,
        "metrics": metrics,
        **({"stage_metrics": stages} if stages is not None else {}),
        "controller_report": controller_report,
        "figures": summarise(result),
        "versions": {"monorail_sim": __version__, "python": platform.python_version(),
                     "numpy": np.__version__, "mujoco": _mujoco_version()},
    }
    if stop.requested and result.status == "complete":  # a signal while writing
        result.message = (f"interrupted by {stop.requested} while writing the results; the run"
                          f" had completed to t = {sim_time:.4f} s and its recordings are whole")
        result.status = summary["status"] = "interrupted"
        summary["message"] = result.message
    return result, summary


def with_duration(scenario, duration: float):
    """The scenario with its ``duration`` set to ``duration`` [s], validated again.

    Raises
    ------
    ScenarioError
        For a duration the scenario schema refuses (not finite, <= 0, past the route's end).
    """
    with warnings.catch_warnings():  # its design-rule findings were given when it was loaded
        warnings.simplefilter("ignore", ScenarioWarning)
        return override(scenario, {"duration": duration})


class _NoPandas:
    """Import finder that answers ``import pandas`` with ModuleNotFoundError."""

    def find_spec(self, name, path=None, target=None):
        if name == "pandas":
            raise ModuleNotFoundError("pandas: left out of this process", name=name)
        return None


def convert_without_pandas() -> bool:
    """Have pyarrow convert this process's recordings without importing pandas.

    pyarrow imports pandas the first time it converts anything (``pyarrow.array`` asks
    whether its input is a pandas object), and rerun converts every batch it is given with
    it: pandas and the ``pyarrow.compute`` it brings are about 40 MB of the flagship run's
    resident memory. Called before the first conversion, this lets pyarrow find pandas
    missing, which it asks once a process. For a process that has no other use for pandas
    (``monorail-sim run``): in this process ``pyarrow.array`` then treats a pandas Series
    as a plain sequence and nanosecond durations convert to ``datetime.timedelta`` (which
    refuses those not whole microseconds), until a pyarrow function that needs pandas
    (``Table.to_pandas``, ``Table.from_pandas``) imports it. ``import pandas`` itself still
    works.

    Returns
    -------
    bool
        False if pandas was imported already (nothing changes), else True.
    """
    if "pandas" in sys.modules:
        return False
    import pyarrow as pa

    finder = _NoPandas()
    sys.meta_path.insert(0, finder)
    try:
        pa.array([])
    finally:
        sys.meta_path.remove(finder)
    return True


def _recorder(scenario, world, out, opened: list):
    """The ``record`` callback of the model protocol: the run's MCAP and Rerun recorders
    (``outputs.mcap``, ``outputs.rerun``), appended to ``opened``; None without them."""
    if out is None or not (scenario.outputs.mcap or scenario.outputs.rerun):
        return None
    from monorail_sim.record import open_recorders

    def record(names, units, bodies) -> list:
        meta = {"scenario": scenario.name, "model": scenario.model,
                "controller": scenario.controller.name, "seed": scenario.seed,
                "physics_step": scenario.physics_step}
        rec = open_recorders(out, meta=meta, channel_names=list(names), units=list(units),
                             body_names=list(bodies), guideway=world.guideway,
                             scenario_text=getattr(scenario, "source_text", "") or "",
                             params_text=Path(scenario.vehicle).read_text(),
                             mcap=scenario.outputs.mcap, rerun=scenario.outputs.rerun)
        opened.append(rec)
        return [rec]

    return record


def load_run(path) -> RunResult:
    """A run made earlier, from its folder's ``run.mcap`` (or the MCAP file itself)."""
    from monorail_sim.record import read_mcap

    path = Path(path)
    mcap = path / "run.mcap" if path.is_dir() else path
    if not mcap.is_file():
        raise FileNotFoundError(f"{path}: no run.mcap to read (run with outputs.mcap: true)")
    return read_mcap(mcap)


class _Interrupted(Exception):
    """Internal: a signal during set-up or settling (or a model without a loop to ask)."""


class _StopRequest:
    """A stop asked for by SIGINT or SIGTERM, answered as the run's phase allows.

    Before the run starts (the output folder being taken) and while the results are
    written, the request is noted and the work goes on: both take well under a second.
    During set-up and settling, and in the reduced and quarter-car models, the signal raises
    :class:`_Interrupted` at once (nothing is recorded there yet). While the co-simulation
    loop runs it sets ``stop_requested``, so the loop ends after its step and keeps what
    it recorded.
    """

    def __init__(self) -> None:
        self.requested: str | None = None  # the signal's name
        self.phase = "start"
        self._sim = None

    def set_up(self) -> None:
        """Set-up begins: a signal (also one noted before) raises from here on."""
        self.phase = "set-up and settling"
        if self.requested:
            raise _Interrupted(self._message())

    @property
    def sim(self):
        return self._sim

    @sim.setter
    def sim(self, sim) -> None:
        self._sim = sim
        self.phase = "run"
        if self.requested:
            sim.stop_requested = True

    def writing(self) -> None:
        """The results are being written: a signal is noted, not acted on."""
        self.phase = "writing"
        self._sim = None

    def _message(self) -> str:
        return (f"interrupted by {self.requested} during {self.phase}, before t = 0:"
                " nothing recorded")

    def __call__(self, name: str = "SIGINT") -> None:
        first = self.requested is None
        self.requested = self.requested or name
        if self.phase == "run":
            self._sim.stop_requested = True
        elif (self.phase == "set-up and settling" and first
              and threading.current_thread() is threading.main_thread()):
            raise _Interrupted(self._message())  # from another thread: noted, see sim


@contextlib.contextmanager
def _stop_on_signals(stop: _StopRequest):
    """Turn SIGINT and SIGTERM into ``stop(signal name)`` (see :class:`_StopRequest`).

    Outside the main thread (a worker of a sweep) signals cannot be caught: nothing is
    installed there.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def request(signum, frame):
        stop(signal.Signals(signum).name)

    previous = {s: signal.signal(s, request) for s in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for s, handler in previous.items():
            signal.signal(s, handler)


@contextlib.contextmanager
def _stop_when(should_stop, stop: _StopRequest):
    """Poll ``should_stop()`` ten times a second and pass a reason it returns to ``stop``."""
    if should_stop is None:
        yield
        return
    done = threading.Event()

    def watch() -> None:
        while not done.wait(0.1):
            reason = should_stop()
            if reason:
                stop(reason)
                return

    watcher = threading.Thread(target=watch, name="monorail-stop-watch", daemon=True)
    watcher.start()
    try:
        yield
    finally:
        done.set()
        watcher.join()


def _mujoco_version() -> str:
    import mujoco

    return mujoco.__version__
