"""Open runs in the Rerun viewer, overlaid, or render a PNG.

Several ``.rrd`` runs are merged into one Rerun recording with a layout that lists every
run (:func:`merge_runs`): their entity paths differ by the run's name (its controller),
so the runs of one scenario with different controllers overlay in the same plots.
(``rerun rrd route --recording-id`` would do the merge, but panics on these files in
rerun 0.41; the chunks are copied with ``rerun.chunk.RrdReader`` instead.) ``.mcap``
files are opened as they are: Rerun converts them, each is its own recording.

Screenshots render headless on Vulkan (Mesa's software ``lavapipe`` works). The default
method drives a headless viewer (``rerun.Viewer``): it streams every chunk in, last the
one chunk of an entity that has no other (a run's status), waits until the viewer has that
entity, pauses at a chosen time and saves the screenshot, so the picture never shows a
half-loaded recording. ``method="cli"`` runs ``rerun FILES --headless --renderer vulkan
--screenshot-to PNG`` instead, which shoots after the first frames, often before the
viewer has fetched the plots' data.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import tempfile
import time
import uuid
import warnings
from collections import Counter
from pathlib import Path

import rerun as rr

from monorail_sim.record import blueprint
from monorail_sim.record.rerun_writer import APPLICATION_ID, TIMELINE

RUN_FILES = ("run.rrd", "run.mcap")
# estimate: a headless software-rendered screenshot of a few-MB recording takes 2-10 s
SCREENSHOT_TIMEOUT = 120.0
SCREENSHOT_SIZE = "1600x900"
# estimate: time for the CLI viewer to exit by itself once the screenshot is written [s]
EXIT_GRACE = 10.0
NO_ADAPTER_HINT = ("no usable Vulkan adapter; on Debian/Ubuntu install 'mesa-vulkan-drivers "
                   "libvulkan1' for software rendering")


class ViewerError(RuntimeError):
    """The Rerun viewer did not start or produce its output."""


def rerun_executable() -> str:
    """Path of the ``rerun`` command-line tool."""
    exe = shutil.which("rerun")
    if exe is None:
        raise ViewerError("the 'rerun' command is not on PATH; install rerun-sdk "
                          "(pip install rerun-sdk) in this environment")
    return exe


def resolve(paths) -> list[Path]:
    """Recording files to open; a folder gives run.rrd or run.mcap.

    Raises
    ------
    FileNotFoundError
        If a path does not exist or a folder holds neither file.
    ValueError
        If a file is neither .rrd nor .mcap, or no path is given.
    """
    out = []
    for p in map(Path, paths):
        if p.is_dir():
            found = [p / name for name in RUN_FILES if (p / name).is_file()]
            if not found:
                raise FileNotFoundError(f"{p}: no {' or '.join(RUN_FILES)} in this folder")
            out.append(found[0])
        elif p.is_file():
            if p.suffix not in (".rrd", ".mcap"):
                raise ValueError(f"{p}: not a recording (expected .rrd or .mcap, or a run folder)")
            out.append(p)
        else:
            raise FileNotFoundError(f"{p}: no such file or folder")
    if not out:
        raise ValueError("no recordings given")
    return out


def run_contents(entity_paths) -> tuple[list[str], list[str]]:
    """Run labels and plot groups among a run's entity paths."""
    labels = sorted({m.group(1) for p in entity_paths
                     if (m := re.match(r"/?world/([^/]+)/vehicle(/|$)", p))
                     or (m := re.match(r"/?run/([^/]+)/", p))})
    groups = sorted({m.group(1) for p in entity_paths for label in labels
                     if (m := re.match(rf"/?plots/(.+)/{re.escape(label)}$", p))})
    return labels, groups


def repair_rrd(rrd: Path, out: Path) -> Path:
    """Rewrite what can be read of a cut .rrd (a killed run)."""
    proc = subprocess.run([rerun_executable(), "rrd", "merge", "--continue-on-error", str(rrd),
                           "-o", str(out)], capture_output=True, text=True, check=False)
    if proc.returncode != 0 or not out.exists():
        raise ViewerError(f"{rrd}: cannot be read or repaired: {proc.stderr.strip()[-2000:]}")
    return out


def _chunks(rrd: Path) -> list:
    """Every recording chunk of a .rrd, repairing a cut file."""
    from rerun.chunk import RrdReader

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # a cut file has no footer: rerun warns, then fails
        try:
            return list(RrdReader(rrd).stream())
        except RuntimeError:
            with tempfile.TemporaryDirectory() as tmp:
                return list(RrdReader(repair_rrd(rrd, Path(tmp) / "repaired.rrd")).stream())


def load_runs(rrds):
    """Chunks of several runs and a layout that overlays them.

    Parameters
    ----------
    rrds : sequence of Path
        Our .rrd files, one run each.

    Returns
    -------
    chunks : list
        Every recording chunk of every file (``rerun.chunk.Chunk``).
    layout : rerun.blueprint.Blueprint
        Views of all runs.

    Raises
    ------
    ValueError
        If two runs have the same name (they would write over each other).
    """
    chunks, labels, groups, owner = [], [], set(), {}
    for rrd in rrds:
        these = _chunks(rrd)
        run_labels, run_groups = run_contents({c.entity_path for c in these})
        for label in run_labels:
            if label in owner:
                raise ValueError(f"{rrd} and {owner[label]} are both runs named {label!r} "
                                 "(the controller name); open them one at a time")
            owner[label] = rrd
            labels.append(label)
        groups.update(run_groups)
        chunks += these
    return chunks, blueprint.run_blueprint(labels, sorted(groups))


def merge_runs(rrds, out: Path) -> Path:
    """Write runs into one recording with an overlay layout."""
    chunks, layout = load_runs(rrds)
    rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"runs-{uuid.uuid4()}")
    rec.save(out, default_blueprint=layout)
    rr.send_chunks(chunks, recording=rec)
    rec.flush()
    rec.disconnect()
    return out


def check_mcaps(mcaps) -> None:
    """Refuse a cut or damaged MCAP: Rerun's loader shows it as an empty recording.

    Raises
    ------
    ViewerError
        Naming the file, where it is cut or damaged and what is missing, and what to open
        instead (the run's run.rrd, which is repaired when cut, or ``load_run``).
    """
    from monorail_sim.record.mcap_reader import damage

    for mcap in mcaps:
        report = damage(mcap)
        if report is None:
            continue
        rrd = Path(mcap).parent / "run.rrd"
        instead = (f"view {rrd} instead (a cut .rrd is repaired)" if rrd.is_file() else
                   "monorail_sim.run.load_run reads the part before it")
        raise ViewerError(f"{report}. The viewer cannot show a cut or damaged MCAP (it would "
                          f"be empty): {instead}")


def view(paths, web: bool = False, screenshot: Path | None = None, *,
         at: float = 0.5, method: str = "client", timeout: float = SCREENSHOT_TIMEOUT,
         window_size: str = SCREENSHOT_SIZE):
    """Open runs in the Rerun viewer, or render them to a PNG.

    Parameters
    ----------
    paths : sequence of path-like
        Run folders (holding run.rrd or run.mcap), .rrd or .mcap files. Several .rrd
        runs are overlaid, each named by its controller.
    web : bool
        Serve the web viewer on localhost (``rerun --web-viewer``) instead of a window.
    screenshot : path-like, optional
        Render headless to this PNG and return when it is written.
    at : float
        Screenshot time as a fraction of the recorded time (0 start, 1 end); client only.
    method : str
        ``client`` (default, waits for all data) or ``cli`` (``--screenshot-to``).
    timeout : float
        Longest wait for the screenshot [s].
    window_size : str
        Screenshot size ``WIDTHxHEIGHT`` in logical points; cli only (the client's
        headless viewer is 1920x1080).

    Returns
    -------
    subprocess.Popen or pathlib.Path
        The viewer process (it keeps running), or the PNG path.

    Raises
    ------
    ViewerError
        If ``rerun`` is missing, the renderer cannot start or no screenshot appears in time,
        or an MCAP is cut (a killed run) or damaged (:func:`check_mcaps`).
    """
    files = resolve(paths)
    rrds = [f for f in files if f.suffix == ".rrd"]
    mcaps = [f for f in files if f.suffix == ".mcap"]
    check_mcaps(mcaps)
    if screenshot is not None:
        if method not in ("client", "cli"):
            raise ValueError(f"method: must be 'client' or 'cli', got {method!r}")
        if method == "client":
            try:
                return _client_screenshot(rrds, mcaps, Path(screenshot), at, timeout)
            except ViewerError as exc:
                # the CLI shows why the viewer failed (its output is captured), or works
                client_error = exc
        else:
            client_error = None
    # the viewer reads the merged file while it runs: it stays in the temp folder
    work = Path(tempfile.mkdtemp(prefix="monorail-view-"))
    if len(rrds) > 1:
        files = [merge_runs(rrds, work / "runs.rrd")] + mcaps
    args = [rerun_executable()] + [str(f) for f in files]
    if screenshot is None:
        if web:
            args += ["--web-viewer", "--bind", "127.0.0.1"]
        return subprocess.Popen(args)
    try:
        png = _cli_screenshot(args, Path(screenshot), timeout, window_size, work)
    except ViewerError as exc:
        if client_error is not None:
            raise ViewerError(f"{exc}\n(the headless client failed first: {client_error})") from exc
        raise
    finally:
        shutil.rmtree(work, ignore_errors=True)
    if client_error is not None:
        warnings.warn(f"the headless client failed ({client_error}); the CLI screenshot may "
                      "show the recording half loaded", stacklevel=2)
    return png


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _target(png: Path) -> Path:
    png = png.resolve()
    png.parent.mkdir(parents=True, exist_ok=True)
    if png.exists():
        png.unlink()
    return png


def _client_screenshot(rrds, mcaps, png: Path, at: float, timeout: float) -> Path:
    if not 0.0 <= at <= 1.0:
        raise ValueError(f"at: must be within [0, 1], got {at!r}")
    png = _target(png)
    chunks, layout = load_runs(rrds) if rrds else ([], None)
    old = os.environ.get("WGPU_BACKEND")
    os.environ["WGPU_BACKEND"] = "vulkan"  # the viewer child inherits it
    try:
        client = rr.Viewer.spawn(headless=True, port=_free_port(), hide_welcome_screen=True)
    except Exception as exc:  # noqa: BLE001 - re-raised with the reason
        raise ViewerError(f"the headless Rerun viewer did not start ({NO_ADAPTER_HINT}?): "
                          f"{exc}") from exc
    finally:
        if old is None:
            os.environ.pop("WGPU_BACKEND", None)
        else:
            os.environ["WGPU_BACKEND"] = old
    try:
        deadline = time.monotonic() + timeout
        marker = None
        if rrds:
            chunks, marker = _marker_last(chunks)
            rec = rr.RecordingStream(APPLICATION_ID, recording_id=f"runs-{uuid.uuid4()}")
            rec.connect_grpc(client.url, default_blueprint=layout)
            rr.send_chunks(chunks, recording=rec)
            rec.flush()
        if mcaps:
            client.open([str(m) for m in mcaps], navigate=not rrds)
        span = _wait_loaded(client, marker, deadline)
        if span is None:
            last = f" and {marker} (sent last)" if marker else ""
            raise ViewerError(f"the viewer had not loaded the '{TIMELINE}' timeline{last} "
                              f"after {timeout} s")
        t0, t1 = span
        client.set_time(TIMELINE, duration=(t0 + at * (t1 - t0)) * 1e-9, play_state="paused")
        client.save_screenshot(str(png))
        if rrds:
            rec.disconnect()
    except ViewerError:
        raise
    except Exception as exc:  # noqa: BLE001 - re-raised with the viewer's log
        logs = "\n".join(f"{e.level} {e.message}" for e in _logs(client))
        raise ViewerError(f"headless screenshot failed: {exc}\n"
                          f"viewer log:\n{logs[-3000:]}") from exc
    finally:
        client.quit()
    if not png.exists():
        raise ViewerError(f"the viewer did not write {png}")
    return png


def _marker_last(chunks) -> tuple[list, str | None]:
    """The chunks with one whose entity has no other chunk moved last, and that entity.

    The viewer takes in a stream's chunks in the order sent: once that entity is in, all
    of them are.
    """
    counts = Counter(c.entity_path for c in chunks)
    last = next((k for k in reversed(range(len(chunks)))
                 if counts[chunks[k].entity_path] == 1), None)
    if last is None:
        return list(chunks), None
    return chunks[:last] + chunks[last + 1:] + [chunks[last]], chunks[last].entity_path


def _wait_loaded(client, marker: str | None, deadline: float):
    """Time range of the active recording once everything sent has arrived, or None.

    Arrived: nothing loading and, for the chunks we sent, the last one's entity
    (``marker``) in the recording; without a marker, the time range unchanged over three
    polls (0.6 s).
    """
    span, steady = None, 0
    while time.monotonic() < deadline:
        time.sleep(0.1 if marker else 0.2)
        state = client.get_state()
        now = None if state.loading else _span(state)
        steady = steady + 1 if now is not None and now == span else 0
        span = now
        if span is not None and (_has_entity(client, marker) if marker else steady >= 3):
            return span
    return None


def _has_entity(client, path: str) -> bool:
    try:
        return bool(client.get_recording_schema(entity_path=path, paths_only=True).entities)
    except Exception:  # noqa: BLE001 - the viewer answers NotFound until it is in
        return False


def _span(state):
    for rec in state.recordings:
        if state.active_recording is not None and rec.store_id != state.active_recording:
            continue
        for tl in rec.timelines:
            if tl.name == TIMELINE and tl.start is not None and tl.end is not None:
                return tl.start, tl.end
    return None


def _logs(client) -> list:
    try:
        return client.get_logs()
    except Exception:  # noqa: BLE001 - best effort while reporting another error
        return []


def _cli_screenshot(args, png: Path, timeout: float, window_size: str, work: Path) -> Path:
    png = _target(png)
    args = args + ["--headless", "--renderer", "vulkan", "--screenshot-to", str(png),
                   "--window-size", window_size, "--port", "auto", "--bind", "127.0.0.1",
                   "--hide-welcome-screen"]
    log = work / "rerun.log"
    with open(log, "w") as out:
        # own process group: `rerun` is a Python shim that starts the viewer as its child
        proc = subprocess.Popen(args, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
        deadline = time.monotonic() + timeout
        try:
            while time.monotonic() < deadline:
                if png.exists() and png.stat().st_size > 0:
                    try:
                        proc.wait(timeout=EXIT_GRACE)
                    except subprocess.TimeoutExpired:
                        pass
                    return png
                if proc.poll() is not None:
                    break
                time.sleep(0.1)
        finally:
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait()
    text = log.read_text(errors="replace")
    if png.exists() and png.stat().st_size > 0:
        return png
    hint = f" ({NO_ADAPTER_HINT})" if "adapter" in text.lower() else ""
    state = "timed out" if proc.returncode == -signal.SIGKILL else f"exited with {proc.returncode}"
    reason = [line.strip() for line in text.splitlines()
              if "panicked" in line or "error" in line.lower()][:5]
    raise ViewerError(f"rerun headless screenshot {state} without writing {png}{hint}: "
                      + " | ".join(reason) + f"\nviewer output:\n{text.strip()[-3000:]}")
