"""A run's files: summary, MCAP and Rerun written as the run goes, read back, killed runs."""

from __future__ import annotations

import json
import re
import signal
import subprocess
import sys
import time
import warnings

import numpy as np
import pytest

from monorail_sim.run import load_run, run_scenario
from monorail_sim.scenario import loads

# 200 s of a sampled controller: about 10 s of running (an open-loop run now takes 3)
LONG = ("name: long\nspeed: 15.0\ntrack:\n  segments:\n    - {type: straight, length: 3000}\n"
        "settle: 0.5\ncontroller: {name: blf}\n")


def test_run_folder_round_trip(tmp_path):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        sc = loads("name: short\nspeed: 12.0\ntrack:\n  segments:\n"
                   "    - {type: straight, length: 30}\n"
                   "    - {type: circular, length: 60, radius: 150, cant: 0.05, hand: left}\n"
                   "roughness: {running: {psd: iso8608, class: A}}\nsettle: 0.5\n", "s.yaml")
    result, summary = run_scenario(sc, tmp_path / "run", duration=2.0)
    for name in ("summary.json", "run.mcap", "run.rrd"):
        assert (tmp_path / "run" / name).stat().st_size > 0
    back = load_run(tmp_path / "run")
    assert back.names == result.names
    np.testing.assert_allclose(back.time, result.time, atol=1e-9)
    for name in result.names:
        ref = result[name]
        stored = ref if name.endswith("/station") else ref.astype(np.float32)
        np.testing.assert_array_equal(back[name], stored.astype(back[name].dtype), err_msg=name)
    assert back.poses.time.size == result.poses.time.size == 101  # 50 Hz over 2 s, both ends
    verify = subprocess.run(["rerun", "rrd", "verify", str(tmp_path / "run" / "run.rrd")],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr


def test_pyarrow_converts_without_pandas_and_pandas_still_imports():
    """After convert_without_pandas, pyarrow's conversions leave pandas out; it imports."""
    code = ("import sys\nimport numpy as np\nimport pyarrow as pa\n"
            "from monorail_sim.run import convert_without_pandas\n"
            "assert convert_without_pandas()\n"
            "assert pa.array(np.arange(3.0)).to_pylist() == [0.0, 1.0, 2.0]\n"
            "assert pa.array(['a']).to_pylist() == ['a']\n"
            "assert 'pandas' not in sys.modules\n"
            "import pandas as pd\n"
            "assert pa.Table.from_pandas(pd.DataFrame({'a': [1.0]})).num_rows == 1\n"
            "assert not convert_without_pandas()  # imported: nothing to do\n")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr


def _start(tmp_path):
    scenario = tmp_path / "long.yaml"
    scenario.write_text(LONG)
    out = tmp_path / "run"
    proc = subprocess.Popen([sys.executable, "-m", "monorail_sim.cli", "run", str(scenario),
                             "--out", str(out), "--quiet"], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 60.0
    while not (out / "run.mcap").exists() and time.monotonic() < deadline:
        time.sleep(0.1)
    return proc, out


def test_sigkill_leaves_readable_chunks(tmp_path):
    proc, out = _start(tmp_path)
    time.sleep(5.0)  # several seconds of simulated time, flushed chunk by chunk
    size = (out / "run.mcap").stat().st_size
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    assert size > 0
    back = load_run(out)
    assert back.time.size > 1000 and np.all(np.isfinite(back["car_body/lateral"]))
    assert json.loads((out / "summary.json").read_text())["status"] == "running"


def test_sigint_leaves_valid_files_and_an_interrupted_summary(tmp_path):
    proc, out = _start(tmp_path)
    time.sleep(4.0)
    proc.send_signal(signal.SIGINT)
    proc.communicate(timeout=120)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["status"] == "interrupted"
    back = load_run(out)
    assert back.time[-1] == pytest.approx(summary["simulated_time_s"] - 0.001, abs=2e-3)
    verify = subprocess.run(["rerun", "rrd", "verify", str(out / "run.rrd")],
                            capture_output=True, text=True)
    assert verify.returncode == 0, verify.stderr


def test_view_screenshot_of_a_killed_runs_mcap_exits_non_zero_saying_it_was_cut(tmp_path):
    proc, out = _start(tmp_path)
    mcap = out / "run.mcap"
    deadline = time.monotonic() + 60.0
    while mcap.stat().st_size < 2_000_000 and time.monotonic() < deadline:
        time.sleep(0.1)  # a few chunks flushed
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    png = tmp_path / "x.png"
    shot = subprocess.run([sys.executable, "-m", "monorail_sim.cli", "view", str(mcap),
                           "--screenshot", str(png)], capture_output=True, text=True,
                          timeout=300)
    assert shot.returncode == 1, shot.stdout + shot.stderr
    last = shot.stderr.strip().splitlines()[-1]
    assert re.fullmatch(
        re.escape(f"error: {mcap}: the recording is cut at byte ") + r"\d+ of \d+ \((a record "
        r"runs past the end of the file|the file ends without a footer): the run was killed or"
        r" the file is truncated\); samples read up to t = [0-9.]+ s; missing: everything "
        r"later, and the run's status record"
        + re.escape(". The viewer cannot show a cut or damaged MCAP (it would be empty): "
                    f"view {out / 'run.rrd'} instead (a cut .rrd is repaired)"), last), last
    assert not png.exists()


@pytest.mark.slow
def test_the_flagship_run_peaks_within_400_mb(root, tmp_path):
    """Issue 12: ``monorail-sim run`` of the flagship, its files written, within 400 MB.

    The peak resident memory of the command's own process (VmHWM, what
    ``/usr/bin/time -f %M`` gives); 366-381 MB when measured. Not the child's
    ``ru_maxrss``: Linux folds the parent's resident memory into a child's at exec, so a
    child of a large pytest process reads as large as pytest.
    """
    out, peak = tmp_path / "r200", tmp_path / "peak"
    code = ("import sys\n"
            "from monorail_sim.cli import program\n"
            "sys.argv = ['monorail-sim', 'run', sys.argv[1], '--out', sys.argv[2], '--quiet']\n"
            "try:\n"
            "    program()\n"
            "finally:\n"
            "    status = open('/proc/self/status').read()\n"
            "    line = next(l for l in status.splitlines() if l.startswith('VmHWM:'))\n"
            "    open(" + repr(str(peak)) + ", 'w').write(line.split()[1])\n")
    proc = subprocess.run([sys.executable, "-c", code,
                           str(root / "scenarios" / "thesis_sec6_1_r200_blf.yaml"), str(out)],
                          stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    assert proc.returncode == 0, proc.stderr
    assert json.loads((out / "summary.json").read_text())["status"] == "complete"
    kb = int(peak.read_text())
    assert kb <= 400_000, f"{kb} kB"
