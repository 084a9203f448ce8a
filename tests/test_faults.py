"""Faults: killed runs, torn and corrupt rows, two runs in one folder — nothing lost, nothing misread."""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

from .conftest import CIRCUITS, ROOT

ENV = {**os.environ, "PYTHONPATH": str(ROOT)}


def _cmd(out, circuit="crane", *extra):
    return [sys.executable, "-m", "cli", "optimize", str(CIRCUITS / f"{circuit}.yaml"), "--out", str(out),
            "--json", str(out / "r.json"), *extra]


def _result(out):
    r = json.loads((out / "r.json").read_text())
    return r["best"], r["stages"]


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    out = tmp_path_factory.mktemp("full")
    subprocess.run(_cmd(out), check=True, env=ENV, capture_output=True)
    return out, _result(out)


def _rows(log):
    return log.read_text().splitlines() if log.exists() else []


@pytest.mark.parametrize("after", [5, 30, 70])
def test_sigkill_at_several_moments_then_resume_is_identical(tmp_path, reference, after):
    proc = subprocess.Popen(_cmd(tmp_path), env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    log, t0 = tmp_path / "evaluations.csv", time.time()
    while time.time() - t0 < 120 and len(_rows(log)) <= after and proc.poll() is None:
        time.sleep(0.01)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    r = subprocess.run(_cmd(tmp_path, "crane", "--resume"), env=ENV, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert _result(tmp_path) == reference[1]


@pytest.mark.parametrize("damage", ["after_last_comma", "inside_status", "digit_changed", "inside_number"])
def test_torn_or_corrupt_rows_are_recomputed_not_misread(tmp_path, reference, damage):
    """Before: a row cut after its last comma was read as a failed evaluation and --resume ended
    on another optimum. Each row now carries a checksum: a damaged row is simulated again."""
    src = (reference[0] / "evaluations.csv").read_text().splitlines()
    rows = src[:40]
    last = rows[-1]
    if damage == "after_last_comma":
        rows[-1] = last[: last.rindex(",") + 1]
    elif damage == "inside_status":
        rows[-1] = last[: last.index(",ok,") + 2]
    elif damage == "digit_changed":     # a middle row with one digit altered, fully formed otherwise
        i = 20
        rows[i] = rows[i].replace("5", "6", 1) if "5" in rows[i] else rows[i].replace("1", "2", 1)
    else:
        rows[-1] = last[: len(last) // 3]
    (tmp_path / "evaluations.csv").write_text("\n".join(rows) + ("\n" if damage != "inside_number" else ""))
    r = subprocess.run(_cmd(tmp_path, "crane", "--resume"), env=ENV, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert _result(tmp_path) == reference[1]


def test_a_second_run_into_a_running_ones_folder_is_refused(tmp_path, reference):
    first = subprocess.Popen(_cmd(tmp_path), env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    log, t0 = tmp_path / "evaluations.csv", time.time()
    while time.time() - t0 < 120 and len(_rows(log)) < 3:
        time.sleep(0.01)
    second = subprocess.run(_cmd(tmp_path), env=ENV, capture_output=True, text=True)
    assert second.returncode == 2 and "another hydro run" in second.stderr, second.stderr
    assert len([ln for ln in second.stderr.splitlines() if ln.startswith("error:")]) == 1
    assert first.wait(timeout=300) == 0
    assert _result(tmp_path) == reference[1]                     # the first run's results, whole
    rows = _rows(log)
    assert len(rows) == len(set(rows))                           # no duplicated, interleaved rows


def test_a_second_run_after_a_finished_one_keeps_the_first_log(tmp_path, reference):
    for _ in range(2):
        subprocess.run(_cmd(tmp_path), check=True, env=ENV, capture_output=True)
    assert (tmp_path / "evaluations.previous.csv").read_text() == (tmp_path / "evaluations.csv").read_text()
