"""Rerun recorder of a run (run.rrd), streamed as it goes.

Entities (``<run>`` is the run's label, its controller name, so runs overlay):

- ``world/guideway/beam`` (Mesh3D, the beam with cant over the whole route) and
  ``world/guideway/centreline`` (LineStrips3D), static;
- ``world/<run>/vehicle/<body>``: Transform3D over time and the body's static shapes
  (Boxes3D; wheels Cylinders3D under their bogie, ``.../bogie_front/run_FL``). A wheel
  only spins on its hinge, which a plain cylinder does not show: by default its pose
  relative to the bogie is logged once (``wheel_poses=True`` logs every pose);
- ``world/<run>/vehicle/<bogie>/tire_forces``: Arrows3D of the tire normal forces beside
  the nominal contact points (:attr:`scene.Tire.force_origin`), along the beam's normal,
  length proportional to the force, coloured by load
  (blue unloaded, green nominal, red twice nominal), magenta when contact is lost;
  ``.../lost_contact``: a marker at each tire that has lost contact, and the tire itself
  turns magenta while it is off the beam;
- ``world/<run>/path``: the travelled path of the car body (segments over time, shown
  from the start up to the time cursor);
- ``plots/<group>/<run>``: Scalars of the main channels (:data:`SERIES`), one series per
  element of the group (:func:`series_group`: ``plots/lateral/<run>`` holds car_body,
  bogie_front and bogie_rear), sent in bulk with ``send_columns`` at ``series_rate``
  (default 200 Hz: every 5th sample of a 1 kHz run; the MCAP keeps every sample);
- ``run/<run>/scenario``, ``.../parameters``, ``.../meta``, ``.../status``: TextDocuments.

Time is the ``time`` timeline (a duration, the simulated time).

The run streams into the file every ``send_every`` of simulated time, one chunk per entity
and send, so a killed run keeps what was sent; ``close`` then rewrites the file with each
entity's chunks merged (:data:`PROFILE`): the same rows, a few hundred chunks instead of
thousands, which is what lets the viewer load a long run.
"""

from __future__ import annotations

import fnmatch
import json
import os
import uuid
import warnings
from pathlib import Path

import numpy as np
import rerun as rr
from rerun.chunk import OptimizationProfile, RrdReader

from monorail_sim.record import base, blueprint, scene, topics
from monorail_sim.vehicle import names

APPLICATION_ID = "monorail-sim"
TIMELINE = "time"
# estimate: 200 Hz resolves the 0.5-80 Hz ride-comfort band and keeps a minute of the main
# channels near 10 MB (a Rerun row costs ~28 B beside its values)
SERIES_RATE = 200.0
# estimate: a send writes a chunk per entity, each with ~3 kB of schema; sending every 2 s
# instead of every 0.5 s flush of the run keeps the file as streamed (what a killed run
# leaves) a third smaller; closing merges the chunks whatever this is
SEND_EVERY = 2.0
#: Chunk sizes of the file as closed: rerun's object-store profile (up to 2 MiB and 65536
#: rows a chunk, the target ``rerun rrd stats`` checks against), so each entity of a run of
#: a few minutes is one chunk. Rerun's cost of loading and querying a recording grows with
#: its number of chunks (its guide "Optimize chunk count").
PROFILE = OptimizationProfile.OBJECT_STORE
#: Channels drawn as time series (fnmatch patterns).
SERIES = ("car_body/lateral", "car_body/vertical", "car_body/roll", "car_body/pitch",
          "car_body/yaw", "bogie_*/lateral", "bogie_*/vertical", "bogie_*/roll",
          "bogie_*/yaw", "car_body/accel_*/*", "damper/*/voltage", "damper/*/force",
          "controller/*", "speed", "traction_force", "tire/*/normal_force",
          # the quarter car (chapter 5): its own names only, not the vehicle's
          "sprung/*", "unsprung/*", "suspension/travel", "suspension/travel_rate",
          "tire/deflection", "tire/dynamic_force", "road/profile", "damper/quarter_car/*")
# presentation: arrow length per newton, 1 m per 50 kN [m/N]
ARROW_SCALE = 1.0 / 50e3
# presentation: arrow shaft radius and lost-contact marker radius [m]
ARROW_RADIUS = 0.05
LOST_RADIUS = 0.2
# presentation: contact channel below this counts as lost (channel is 1 in contact, 0 not)
CONTACT_THRESHOLD = 0.5
LOST_COLOUR = (255, 0, 255, 255)


def series_group(channel: str) -> tuple[str, str]:
    """Plot group and series name of a channel.

    ``<body>/<motion>`` -> (``<motion>``, body); ``<body>/accel_<site>/<axis>`` ->
    (``accel/<axis>``, ``accel_<site>``); ``<group>/<element>/<quantity>`` (tire,
    suspension, damper) -> (``<group>/<quantity>``, element); anything else -> (itself,
    itself).
    """
    parts = channel.split("/")
    if len(parts) == 2 and parts[0] in topics.VEHICLE_BODIES:
        return parts[1], parts[0]
    if len(parts) == 3 and parts[0] in topics.VEHICLE_BODIES and parts[1].startswith("accel"):
        site = parts[1] if parts[0] == names.CAR_BODY else f"{parts[0]}/{parts[1]}"
        return f"accel/{parts[2]}", site
    if len(parts) >= 3 and parts[0] in topics.ELEMENT_GROUPS:
        return f"{parts[0]}/{parts[-1]}", "/".join(parts[1:-1])
    return channel, channel


def load_colours(ratio: np.ndarray) -> np.ndarray:
    """RGBA of load ratios: 0 blue, 1 green, 2 and above red."""
    # colour scale only: loads beyond twice nominal share its red end
    r = np.clip(np.nan_to_num(ratio, nan=0.0), 0.0, 2.0)[..., None]
    blue, green, red = (np.array(c, float) for c in ((40, 90, 255), (40, 220, 60), (255, 40, 30)))
    rgb = np.where(r <= 1.0, blue + (green - blue) * r, green + (red - green) * (r - 1.0))
    alpha = np.full(r.shape, 255.0)
    return np.concatenate([rgb, alpha], -1).astype(np.uint8)


def _rgba(colour) -> list[int]:
    return [int(round(255 * c)) for c in colour]


def _xyzw(quat: np.ndarray) -> np.ndarray:
    return quat[..., [1, 2, 3, 0]]


def compact(path, *, recording_id: str, default_blueprint) -> None:
    """Rewrite a closed .rrd with each entity's chunks merged (:data:`PROFILE`).

    Every row stays as it was (row ids, times, values; the recording's properties are among
    its chunks); the file is replaced only once the new one is written. If the rewrite
    fails, the file stays as it was, with a warning.

    One entity at a time: the file's manifest says where each entity's chunks lie, only
    those are read, merged and written before the next entity's. A chunk holds one entity,
    so the result is that of merging the whole recording at once, without holding it all
    (on the flagship: +21 MiB of resident memory at the peak, where merging the whole
    recording was +57 MiB).

    Parameters
    ----------
    path : path-like
        The file; its first recording is kept (our files hold one).
    recording_id : str
        Its recording id.
    default_blueprint : rerun.blueprint.Blueprint
        The layout to store with it (the file's blueprint is not copied).
    """
    path = Path(path)
    tmp = path.with_name(path.name + ".compact")
    try:
        source = RrdReader(path).store()  # the manifest; chunks are read on demand
        rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id,
                                 send_properties=False)
        rec.save(tmp, default_blueprint=default_blueprint)
        for entity in source.schema().entity_paths(include_properties=True):
            merged = source.stream().filter(content=entity).collect(optimize=PROFILE)
            rr.send_chunks(merged, recording=rec)
            del merged
            rec.flush()  # written before the next entity is read
        rec.disconnect()
        os.replace(tmp, path)
    except Exception as exc:  # noqa: BLE001 - the file as it was is complete: keep it
        tmp.unlink(missing_ok=True)
        warnings.warn(f"{path}: not compacted, left as streamed ({exc})", RuntimeWarning,
                      stacklevel=3)


class _Decimator:
    """Picks the first sample of every 1/rate interval, across calls."""

    def __init__(self, rate: float | None):
        if rate is not None and not rate > 0.0:
            raise ValueError(f"rate: must be > 0 Hz, got {rate!r}")
        self.rate, self.last = rate, None

    def __call__(self, time: np.ndarray) -> np.ndarray:
        if self.rate is None:
            return np.ones(time.size, bool)
        # estimate: 1e-6 of an interval absorbs the rounding of accumulated time steps
        key = np.floor(time * self.rate + 1e-6).astype(np.int64)
        prev = np.concatenate(([self.last if self.last is not None else key[0] - 1], key[:-1]))
        keep = key > prev
        self.last = int(key[-1]) if key.size else self.last
        return keep


class RerunRecorder:
    """Stream a run to a Rerun file.

    Parameters
    ----------
    path : path-like
        File to write (``run.rrd``), overwritten.
    meta : dict
        Run metadata; ``meta["controller"]`` names the run (:func:`base.run_label`).
    channel_names, units : list of str
        Numeric channels in the column order of ``write_samples`` rows, and their units.
    body_names : list of str
        Bodies in the order of ``write_poses`` arrays.
    guideway : Guideway or None
        Route; the beam mesh is drawn from its alignment. None (the quarter car): no
        3-D scene.
    scenario_text, params_text : str
        The scenario and vehicle parameter files, verbatim (shown as documents; the
        parameters also size the drawn vehicle).
    versions : dict, optional
        Package versions; default :func:`base.package_versions`.
    series_rate : float or None
        Rate of the time series [Hz] (default :data:`SERIES_RATE`); None for every sample.
    force_rate : float
        Rate of the tire-force arrows [Hz] (default 50, the pose rate).
    label : str, optional
        Run name in entity paths; default from ``meta["controller"]``.
    send_every : float
        Simulated time the writer buffers before it sends to the file [s] (default
        :data:`SEND_EVERY`); a killed run loses at most about this much of the Rerun file.
    wheel_poses : bool
        Log the wheels' poses relative to their bogies at every pose sample (default:
        once, from the first; the wheels then ride with their bogie's transform).
    recording_id : str, optional
        Rerun recording id; default a random UUID (:func:`view.merge_runs` puts several
        runs into one recording to overlay them).
    compact : bool
        On ``close``, rewrite the file with each entity's chunks merged (default); the
        file as streamed has one chunk per entity every ``send_every``.
    """

    def __init__(self, path, *, meta: dict, channel_names, units, body_names, guideway,
                 scenario_text: str = "", params_text: str = "", versions: dict | None = None,
                 series_rate: float | None = SERIES_RATE, force_rate: float = 50.0,
                 label: str | None = None, send_every: float = SEND_EVERY,
                 wheel_poses: bool = False, recording_id: str | None = None,
                 compact: bool = True):
        self.path = Path(path)
        self.channel_names = list(channel_names)
        self.units = list(units)
        if len(self.units) != len(self.channel_names):
            raise ValueError(f"{len(self.channel_names)} channel names but {len(self.units)} units")
        self.body_names = list(body_names)
        self.label = label or base.run_label(meta)
        self.closed = False
        self._series: dict[str, list[int]] = {}
        for i, c in enumerate(self.channel_names):
            if any(fnmatch.fnmatchcase(c, p) for p in SERIES):
                self._series.setdefault(series_group(c)[0], []).append(i)
        self._series_cols = [i for cols in self._series.values() for i in cols]
        self._series_pick = _Decimator(series_rate)
        if not send_every >= 0.0:
            raise ValueError(f"send_every: must be >= 0 s, got {send_every!r}")
        self.send_every = float(send_every)
        self._pending = {"series": [], "forces": [], "poses": []}
        self._pending_t0 = None
        self._force_pick = _Decimator(force_rate)
        # the quarter car (no guideway) has no 3-D scene: nothing to draw
        self._shapes = (scene.vehicle_shapes(scene.load_vehicle_params(params_text))
                        if guideway is not None else scene.VehicleShapes())
        self._forces = self._force_columns()
        self._last_path_point = None
        self._lost: dict[str, bool] = {}
        self.wheel_poses = bool(wheel_poses)
        self.compact = bool(compact)
        self._wheels_logged = False
        self._root = f"world/{self.label}"
        versions = base.package_versions() if versions is None else dict(versions)
        self.recording_id = recording_id or str(uuid.uuid4())
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=self.recording_id,
                                      send_properties=True)
        self.blueprint = blueprint.run_blueprint([self.label], list(self._series))
        self.rec.save(self.path, default_blueprint=self.blueprint)
        self.rec.send_recording_name(f"{meta.get('scenario', 'run')} / {self.label}")
        self._log_static(meta, guideway, scenario_text, params_text, versions)
        self.rec.flush()

    # -- static content ---------------------------------------------------------------
    def _log_static(self, meta, guideway, scenario_text, params_text, versions) -> None:
        rec, sh = self.rec, self._shapes
        if guideway is not None:
            v, n, tri = scene.beam_mesh(guideway.alignment, sh.beam_width, sh.beam_depth)
            rec.log("world/guideway/beam",
                    rr.Mesh3D(vertex_positions=v, vertex_normals=n, triangle_indices=tri,
                              albedo_factor=_rgba(scene.COLOURS["beam"])), static=True)
            line = scene.centreline(guideway.alignment) + [0.0, 0.0, 0.005]
            rec.log("world/guideway/centreline",
                    rr.LineStrips3D([line], colors=[_rgba(scene.COLOURS["centreline"])],
                                    radii=0.02), static=True)
            rec.log(f"{self._root}/path", rr.LineStrips3D.from_fields(
                colors=[_rgba(scene.COLOURS["path"])], radii=[0.05]), static=True)
        bodies = set(self.body_names)
        tracked = {w for f in self._forces.values() for w in f[5]}
        for body in self.body_names:
            path = self._body_path(body, bodies)
            boxes = sh.boxes.get(body, [])
            if boxes:
                colour = scene.COLOURS["body" if sh.kind(body) == "body" else "bogie"]
                rec.log(path, rr.Boxes3D(centers=[b.centre for b in boxes],
                                         sizes=[b.size for b in boxes],
                                         colors=[_rgba(colour)] * len(boxes),
                                         fill_mode="solid"), static=True)
            tire = sh.tires.get(body)
            if tire is not None:
                rot = ([-np.sqrt(0.5), 0.0, 0.0, np.sqrt(0.5)] if tire.axis == "y"
                       else [0.0, 0.0, 0.0, 1.0])
                # a tire whose contact is recorded gets its colour over time (static data
                # would shadow it), see _send_tire_colours
                colours = None if body in tracked else [_rgba(scene.COLOURS["tire"])]
                rec.log(path, rr.Cylinders3D(lengths=[tire.width], radii=[tire.radius],
                                             quaternions=[rr.Quaternion(xyzw=rot)],
                                             colors=colours, fill_mode="solid"), static=True)
        for bogie, (_, _, origins, _, _, _) in self._forces.items():
            rec.log(f"{self._root}/vehicle/{bogie}/tire_forces",
                    rr.Arrows3D.from_fields(origins=origins, radii=[ARROW_RADIUS] * len(origins)),
                    static=True)
            rec.log(f"{self._root}/vehicle/{bogie}/lost_contact",
                    rr.Points3D.from_fields(colors=[LOST_COLOUR], radii=[LOST_RADIUS]), static=True)
        for group, cols in self._series.items():
            series = [f"{series_group(self.channel_names[i])[1]} [{self.label}]" for i in cols]
            rec.log(f"plots/{group}/{self.label}", rr.SeriesLines(names=series), static=True)
        docs = {"scenario": (scenario_text or "", "text/plain"),
                "parameters": (params_text or "", "text/plain"),
                "meta": ("```json\n" + json.dumps({"meta": meta, "versions": versions},
                                                  indent=2, default=str) + "\n```",
                         "text/markdown")}
        for key, (text, media) in docs.items():
            rec.log(f"run/{self.label}/{key}", rr.TextDocument(text, media_type=media),
                    static=True)

    def _body_path(self, body: str, bodies) -> str:
        parent = scene.parent_of(body, bodies)
        if parent is None:
            return f"{self._root}/vehicle/{body}"
        return f"{self._body_path(parent, bodies)}/{body.rpartition('/')[2]}"

    def _force_columns(self) -> dict:
        """Per bogie: force and contact columns, origins, normals, loads."""
        index = {c: i for i, c in enumerate(self.channel_names)}
        out = {}
        for bogie in names.BOGIES:
            wheels = [w for w in self._shapes.tires if w.startswith(bogie + "/")
                      and f"tire/{w}/normal_force" in index]
            if not wheels:
                continue
            tires = [self._shapes.tires[w] for w in wheels]
            force = np.array([index[f"tire/{w}/normal_force"] for w in wheels])
            contact = np.array([index.get(f"tire/{w}/contact", -1) for w in wheels])
            out[bogie] = (force, contact, np.array([t.force_origin for t in tires]),
                          np.array([t.normal for t in tires]),
                          np.array([t.nominal_load for t in tires]), wheels)
        return out

    # -- streamed content -------------------------------------------------------------
    def write_samples(self, time, data) -> None:
        """Append rows of the numeric channels.

        Parameters
        ----------
        time : array_like
            (n,) sample times [s].
        data : array_like
            (n, n_channels) values in ``channel_names`` order [SI units].
        """
        time, data = base.check_samples(time, data, len(self.channel_names))
        self._check_open()
        if time.size == 0:
            return
        keep = self._series_pick(time)
        if keep.any():
            self._pending["series"].append((time[keep], data[keep][:, self._series_cols]))
        keep = self._force_pick(time)
        if keep.any():
            self._pending["forces"].append((time[keep], data[keep]))
        self._maybe_send(time)

    def write_poses(self, time, pos, quat) -> None:
        """Append world poses of the bodies.

        Parameters
        ----------
        time : array_like
            (m,) times [s].
        pos : array_like
            (m, n_bodies, 3) world positions [m].
        quat : array_like
            (m, n_bodies, 4) orientations, quaternion w, x, y, z.
        """
        time, pos, quat = base.check_poses(time, pos, quat, len(self.body_names))
        self._check_open()
        if time.size == 0:
            return
        self._pending["poses"].append((time, pos, quat))
        self._maybe_send(time)

    def _maybe_send(self, time: np.ndarray) -> None:
        self._pending_t0 = time[0] if self._pending_t0 is None else self._pending_t0
        if time[-1] - self._pending_t0 >= self.send_every:
            self.flush()

    def flush(self) -> None:
        """Send everything buffered and flush the file."""
        p = self._pending
        if p["series"]:
            self._send_series(*(np.concatenate(a) for a in zip(*p["series"])))
        if p["forces"]:
            self._send_forces(*(np.concatenate(a) for a in zip(*p["forces"])))
        if p["poses"]:
            self._send_poses(*(np.concatenate(a) for a in zip(*p["poses"])))
        self._pending = {"series": [], "forces": [], "poses": []}
        self._pending_t0 = None
        self.rec.flush()

    def _send_series(self, time: np.ndarray, rows: np.ndarray) -> None:
        t = rr.TimeColumn(TIMELINE, duration=time)
        start = 0
        for group, cols in self._series.items():
            values = rows[:, start:start + len(cols)]
            start += len(cols)
            self.rec.send_columns(
                f"plots/{group}/{self.label}", indexes=[t],
                columns=rr.Scalars.columns(scalars=values.ravel()).partition(
                    [len(cols)] * values.shape[0]))

    def _send_forces(self, time: np.ndarray, data: np.ndarray) -> None:
        t = rr.TimeColumn(TIMELINE, duration=time)
        for bogie, (force, contact, origins, normals, nominal, wheels) in self._forces.items():
            fn = data[:, force]  # (m, k)
            lost = fn <= 0.0
            has = contact >= 0
            if has.any():
                lost[:, has] |= data[:, contact[has]] < CONTACT_THRESHOLD
            self._send_tire_colours(time, wheels, lost)
            vectors = normals[None] * (np.maximum(fn, 0.0) * ARROW_SCALE)[..., None]
            colours = load_colours(fn / nominal)
            colours[lost] = LOST_COLOUR
            k = force.size
            arrows = rr.Arrows3D.columns(vectors=vectors.reshape(-1, 3),
                                         colors=colours.reshape(-1, 4))
            self.rec.send_columns(f"{self._root}/vehicle/{bogie}/tire_forces", indexes=[t],
                                  columns=arrows.partition([k] * time.size))
            points = np.broadcast_to(origins, lost.shape + (3,))[lost]
            self.rec.send_columns(
                f"{self._root}/vehicle/{bogie}/lost_contact", indexes=[t],
                columns=rr.Points3D.columns(positions=points.reshape(-1, 3)).partition(
                    lost.sum(1)))

    def _send_tire_colours(self, time: np.ndarray, wheels, lost: np.ndarray) -> None:
        """Turn a tire magenta while it has lost contact (logged when the state flips)."""
        bodies = set(self.body_names)
        normal, highlight = _rgba(scene.COLOURS["tire"]), list(LOST_COLOUR)
        for j, wheel in enumerate(wheels):
            if wheel not in bodies:
                continue
            state = lost[:, j]
            first = not state[0] if wheel not in self._lost else self._lost[wheel]
            before = np.concatenate(([first], state[:-1]))
            flips = np.flatnonzero(state != before)  # the first sample always logs
            self._lost[wheel] = bool(state[-1])
            if flips.size:
                colours = [highlight if state[i] else normal for i in flips]
                self.rec.send_columns(self._body_path(wheel, bodies),
                                      indexes=[rr.TimeColumn(TIMELINE, duration=time[flips])],
                                      columns=rr.Cylinders3D.columns(colors=colours))

    def _send_poses(self, time: np.ndarray, pos: np.ndarray, quat: np.ndarray) -> None:
        rel_p, rel_q = scene.relative_poses(self.body_names, pos, quat)
        t = rr.TimeColumn(TIMELINE, duration=time)
        bodies = set(self.body_names)
        for i, body in enumerate(self.body_names):
            path = self._body_path(body, bodies)
            if scene.parent_of(body, bodies) is not None and not self.wheel_poses:
                if not self._wheels_logged:
                    self.rec.log(path, rr.Transform3D(translation=rel_p[0, i],
                                                      quaternion=_xyzw(rel_q[0, i])), static=True)
                continue
            self.rec.send_columns(path, indexes=[t],
                                  columns=rr.Transform3D.columns(translation=rel_p[:, i],
                                                                 quaternion=_xyzw(rel_q[:, i])))
        self._wheels_logged = True
        if names.CAR_BODY in self.body_names:
            p = pos[:, self.body_names.index(names.CAR_BODY)]
            start = p[:1] if self._last_path_point is None else self._last_path_point[None]
            segments = np.stack([np.concatenate([start, p[:-1]]), p], 1)
            self.rec.send_columns(f"{self._root}/path", indexes=[t],
                                  columns=rr.LineStrips3D.columns(strips=list(segments)))
            self._last_path_point = p[-1]

    def _check_open(self) -> None:
        if self.closed:
            raise ValueError(f"{self.path}: recorder is closed")

    def close(self, status: str = "complete", message: str = "", meta: dict | None = None) -> None:
        """Log the run's status, flush and close the file, then compact it.

        Parameters
        ----------
        status : str
            ``complete``, ``interrupted`` or ``diverged``.
        message : str
            Why the run stopped early.
        meta : dict, optional
            The run's final metadata (wall time, time reached...), logged beside the status.
        """
        base.check_status(status)
        if self.closed:
            return
        self.flush()
        text = f"{status}\n{message}".strip()
        if meta:
            text += "\n\n" + json.dumps(meta, indent=2, default=str)
        self.rec.log(f"run/{self.label}/status", rr.TextDocument(text), static=True)
        self.rec.flush()
        self.rec.disconnect()
        self.closed = True
        if self.compact:
            compact(self.path, recording_id=self.recording_id, default_blueprint=self.blueprint)

    def __enter__(self):
        return self

    def __exit__(self, exc_type, exc, tb):
        self.close("interrupted" if exc_type else "complete",
                   f"{exc_type.__name__}: {exc}" if exc_type else "")
