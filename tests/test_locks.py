"""One run at a time per output folder (confgas.locks): a second process stops at once naming the
holder; a killed holder leaves no stale lock; the lock is re-entrant within a process."""

import os
import signal
import subprocess
import sys
import time

import h5py
import pytest

from confgas.errors import FolderInUseError
from confgas.locks import output_folder

HOLD = "import sys, time; from confgas.locks import output_folder\nwith output_folder(sys.argv[1]):\n" \
       "    print('held', flush=True); time.sleep(60)"


def holder_process(folder):
    proc = subprocess.Popen([sys.executable, "-c", HOLD, str(folder)], stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "held"
    return proc


def test_a_second_process_is_refused_at_once_and_told_who_holds_the_folder(tmp_path):
    proc = holder_process(tmp_path)
    try:
        start = time.perf_counter()
        with pytest.raises(FolderInUseError, match=f"in use by process {proc.pid}"):
            with output_folder(tmp_path):
                pass
        assert time.perf_counter() - start < 5      # at once, not after a timeout
    finally:
        proc.kill()
        proc.wait()


def test_a_killed_holder_leaves_no_stale_lock(tmp_path):
    proc = holder_process(tmp_path)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    with output_folder(tmp_path):                    # the kernel released the file lock
        assert f'"pid": {os.getpid()}' in (tmp_path / ".confgas.holder").read_text()


def test_re_entrant_within_a_process(tmp_path):
    with output_folder(tmp_path), output_folder(tmp_path / "."):
        pass
    with output_folder(tmp_path):                    # released after the outer block
        pass


def test_two_md_runs_into_one_folder(tmp_path):
    # the case: the second of two concurrent runs exits with one line naming the holder,
    # and the first completes a readable file
    # (the first runs ~5 s, longer than the second's start-up: it still holds the folder then)
    cmd = [sys.executable, "-m", "confgas.md", "seed", "--set", "tau_max=3000", "--set", "snapshots=[]",
           "--set", 'plots=["temperature"]', "--quiet", "--rerun", "--out", str(tmp_path)]
    first = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    for _ in range(200):                             # until the first holds the folder
        if (tmp_path / ".confgas.holder").exists():
            break
        time.sleep(0.05)
    second = subprocess.run(cmd, capture_output=True, text=True)
    assert first.poll() is None, "the first run ended before the second started: lengthen it"
    out, err = first.communicate(timeout=300)
    assert first.returncode == 0, err
    assert second.returncode == 2 and "in use by process" in second.stderr, second.stderr
    with h5py.File(tmp_path / "md.h5") as h5:
        assert h5["observables/temperature/value"].shape[0] > 10
