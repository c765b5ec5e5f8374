"""Processes end with their parent (issue 13, point 4).

SIGINT, SIGTERM and SIGHUP to ``dgvib check --jobs`` and ``dgvib select --jobs`` end every worker
and exit 130, 143 and 129; a SIGKILL of the parent ends the workers too (the kernel's parent-death
signal on Linux, a watchdog thread everywhere). Nothing half-done looks complete: no report on
stdout, no ``--output`` file, no temporary file. The runs are real processes started in a session
of their own, so that what survives is found by the session id in ``/proc`` (Linux only).
"""

from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from dgvib.cli.common import Terminated
from dgvib.io import atomic

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
CATALOGUE = CONFIGS / "catalogues" / "illustrative-conical.toml"
PROC = Path("/proc")

pytestmark = pytest.mark.skipif(
    not (sys.platform.startswith("linux") and (PROC / "self" / "stat").exists()),
    reason="processes are found through /proc",
)

#: Exit status of each signal: 128 + its number.
STATUS: dict[int, int] = {signal.SIGINT: 130, signal.SIGTERM: 143, signal.SIGHUP: 129}


# ---------------------------------------------------------------- processes, from /proc


def _stat(pid: int) -> tuple[str, int, int] | None:
    """(state, parent pid, session id) of a process, None when it is gone."""
    try:
        text = (PROC / str(pid) / "stat").read_text()
    except OSError:
        return None
    fields = text[text.rindex(")") + 2 :].split()  # the name may hold spaces and parentheses
    return fields[0], int(fields[1]), int(fields[3])


def _alive(pid: int) -> bool:
    found = _stat(pid)
    return found is not None and found[0] not in ("Z", "X")  # a zombie is dead, only not reaped yet


def _all_pids() -> list[int]:
    return [int(p.name) for p in PROC.iterdir() if p.name.isdigit()]


def _children(pid: int) -> list[int]:
    return [p for p in _all_pids() if (s := _stat(p)) is not None and s[1] == pid and s[0] not in ("Z", "X")]


def _session(sid: int) -> list[int]:
    return [p for p in _all_pids() if (s := _stat(p)) is not None and s[2] == sid and s[0] not in ("Z", "X")]


def _wait_for_workers(proc: subprocess.Popen[bytes], n: int = 2, timeout: float = 30.0) -> list[int]:
    """The run's worker pids, once ``n`` of them exist (the run still going)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        assert proc.poll() is None, "the run ended before its workers were seen: give it more work"
        workers = _children(proc.pid)
        if len(workers) >= n:
            return workers
        time.sleep(0.02)
    pytest.fail(f"no {n} workers after {timeout} s")


def _none_left(pids: list[int], within: float = 3.0) -> list[int]:
    """The processes among ``pids`` still running after ``within`` seconds (polled)."""
    deadline = time.monotonic() + within
    while time.monotonic() < deadline:
        left = [p for p in pids if _alive(p)]
        if not left:
            return []
        time.sleep(0.05)
    return [p for p in pids if _alive(p)]


def _start(*args: str | Path) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        [sys.executable, "-m", "dgvib", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        start_new_session=True,  # its own session and process group: pgid == sid == pid
    )


def _signal(proc: subprocess.Popen[bytes], signum: int, group: bool) -> tuple[bytes, bytes, float]:
    """Send ``signum`` to the run (``group``: to its whole process group, as a terminal does); its output."""
    started = time.monotonic()
    (os.killpg if group else os.kill)(proc.pid, signum)
    out, err = proc.communicate(timeout=30)
    return out, err, time.monotonic() - started


def _reap(proc: subprocess.Popen[bytes]) -> None:
    """Never leave a run behind, whatever the test found."""
    if proc.poll() is None:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    for pid in _session(proc.pid):
        os.kill(pid, signal.SIGKILL)


# ---------------------------------------------------------------- work that takes a few seconds


@pytest.fixture(scope="module")
def many(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """400 copies of the shipped set: `check --jobs 2` takes ~6 s on 2 cores (200 take 3.3 s)."""
    folder = tmp_path_factory.mktemp("many")
    for i in range(400):
        shutil.copy(CONFIGS / "genset-9l-720.toml", folder / f"set{i:03d}.toml")
    return folder


@pytest.fixture(scope="module")
def big_select(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The selection template in 6 groups, every type allowed: 24**6 ≈ 1.9e8 candidates, a search of
    ~100 s on 2 workers (the tests end it within a few seconds)."""
    text = (CONFIGS / "genset-9l-720-select.toml").read_text(encoding="utf-8")
    names = iter("AABBCCDDEF")
    text = re.sub(r'group = "[^"]+"', lambda _: f'group = "{next(names)}"', text)
    text = text[: text.index("[[select.group]]")]
    path = tmp_path_factory.mktemp("select") / "six-groups.toml"
    path.write_text(text, encoding="utf-8")
    return path


# ---------------------------------------------------------------- dgvib check --jobs


@pytest.mark.parametrize(
    ("signum", "group"),
    [(signal.SIGTERM, False), (signal.SIGINT, False), (signal.SIGHUP, False), (signal.SIGINT, True)],
    ids=["SIGTERM", "SIGINT", "SIGHUP", "Ctrl-C to the group"],
)
def test_check_workers_end_with_the_run(many: Path, tmp_path: Path, signum: int, group: bool) -> None:
    report = tmp_path / "out" / "report.json"
    report.parent.mkdir()
    proc = _start("check", "--jobs", "2", many, "--format", "json", "--output", report)
    try:
        workers = _wait_for_workers(proc)
        out, err, took = _signal(proc, signum, group)
        assert proc.returncode == STATUS[signum], err.decode()
        assert took < 5, took
        assert not _none_left(workers), "workers outlived the run"
        assert not _session(proc.pid), "a process of the run's session survived"
    finally:
        _reap(proc)
    message = "interrupted" if signum == signal.SIGINT else f"terminated ({signal.Signals(signum).name})"
    assert f"dgvib: {message}" in err.decode()
    assert b"Traceback" not in err
    assert out == b""
    assert list(report.parent.iterdir()) == []  # neither a report nor a temporary file


def test_check_terminal_hangup_reaches_every_process(many: Path) -> None:
    """A closed terminal sends SIGHUP to the whole group: the workers die of it, the run exits 129."""
    proc = _start("check", "--jobs", "2", "-q", many)
    try:
        workers = _wait_for_workers(proc)
        _, err, _ = _signal(proc, signal.SIGHUP, group=True)
        assert proc.returncode == 129, err.decode()
        assert not _none_left(workers)
    finally:
        _reap(proc)
    assert b"Traceback" not in err


def test_check_workers_end_when_the_parent_is_killed(many: Path) -> None:
    proc = _start("check", "--jobs", "2", "-q", many)
    try:
        workers = _wait_for_workers(proc)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=30)
        assert proc.returncode == -signal.SIGKILL
        assert not _none_left(workers, within=2.0), "orphaned workers kept running"
        assert not _session(proc.pid)
    finally:
        _reap(proc)


# ---------------------------------------------------------------- dgvib select --jobs


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP], ids=["SIGTERM", "SIGHUP"])
def test_select_is_ended_without_partial_results(big_select: Path, tmp_path: Path, signum: int) -> None:
    """SIGTERM and SIGHUP stop a search at once: no best-so-far report (that is Ctrl-C's), no --write."""
    best = tmp_path / "best.toml"
    proc = _start("select", big_select, "-c", CATALOGUE, "--jobs", "2", "--format", "json", "--write", best)
    try:
        workers = _wait_for_workers(proc)
        out, err, took = _signal(proc, signum, group=False)
        assert proc.returncode == STATUS[signum], err.decode()
        assert took < 5, took
        assert not _none_left(workers)
        assert not _session(proc.pid)
    finally:
        _reap(proc)
    assert f"dgvib: terminated ({signal.Signals(signum).name})" in err.decode()
    assert b"Traceback" not in err
    assert out == b""
    assert list(tmp_path.iterdir()) == []


def test_select_ctrl_c_to_the_group_keeps_the_best_so_far(big_select: Path) -> None:
    """A terminal's Ctrl-C reaches the workers too: they ignore it, the parent collects their best and exits 130."""
    proc = _start("select", big_select, "-c", CATALOGUE, "--jobs", "2", "--format", "json")
    try:
        workers = _wait_for_workers(proc)
        time.sleep(0.5)  # some candidates evaluated
        out, err, took = _signal(proc, signal.SIGINT, group=True)
        assert proc.returncode == 130, err.decode()
        assert not _none_left(workers)
    finally:
        _reap(proc)
    assert b"Traceback" not in err
    report = json.loads(out)
    assert report["interrupted"] is True
    assert 0 < report["evaluated"] < report["space"]
    assert took < 10, took


def test_select_workers_end_when_the_parent_is_killed(big_select: Path) -> None:
    proc = _start("select", big_select, "-c", CATALOGUE, "--jobs", "2")
    try:
        workers = _wait_for_workers(proc)
        proc.send_signal(signal.SIGKILL)
        proc.communicate(timeout=30)
        assert not _none_left(workers, within=2.0)
        assert not _session(proc.pid)
    finally:
        _reap(proc)


# ---------------------------------------------------------------- the worker's watchdog

WATCHED = textwrap.dedent(
    """
    import multiprocessing, os, sys, time
    from dgvib.analysis.selection import end_with_parent

    def child(parent, death_signal):
        end_with_parent(parent, death_signal)
        time.sleep(60)

    if __name__ == "__main__":
        worker = multiprocessing.get_context("fork").Process(target=child, args=(os.getpid(), sys.argv[1] == "1"))
        worker.start()
        print(worker.pid, flush=True)
        time.sleep(60)
    """
)


@pytest.mark.parametrize("death_signal", [False, True], ids=["watchdog alone", "with PR_SET_PDEATHSIG"])
def test_an_orphaned_worker_exits_by_itself(tmp_path: Path, death_signal: bool) -> None:
    """Without the kernel's help (not Linux) the watchdog thread notices the parent's end within ~0.5 s."""
    script = tmp_path / "watched.py"
    script.write_text(WATCHED, encoding="utf-8")
    proc = subprocess.Popen(
        [sys.executable, str(script), "1" if death_signal else "0"], stdout=subprocess.PIPE, start_new_session=True
    )
    try:
        assert proc.stdout is not None
        worker = int(proc.stdout.readline())
        time.sleep(0.3)  # the worker is set up
        assert _alive(worker)
        started = time.monotonic()
        proc.kill()
        proc.wait()
        assert not _none_left([worker], within=3.0)
        assert time.monotonic() - started < (0.5 if death_signal else 2.0)
    finally:
        _reap(proc)


# ---------------------------------------------------------------- atomic writes, interrupted


def _leftovers(folder: Path) -> list[str]:
    return sorted(p.name for p in folder.iterdir() if p.name.startswith(".dgvib-"))


@pytest.mark.parametrize("exc", [Terminated(signal.SIGTERM), KeyboardInterrupt()], ids=["SIGTERM", "Ctrl-C"])
@pytest.mark.parametrize("old", [None, '{"old": true}\n'], ids=["new file", "replacing"])
def test_an_interrupted_atomic_write_leaves_no_temporary_file(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, exc: BaseException, old: str | None
) -> None:
    target = tmp_path / "report.json"
    if old is not None:
        target.write_text(old)

    def interrupted(fd: int) -> None:
        raise exc

    monkeypatch.setattr(atomic.os, "fsync", interrupted)
    with pytest.raises(type(exc)):
        atomic.write_atomic(target, '{"new": true}\n' * 1000, force=True)
    assert _leftovers(tmp_path) == []
    assert (target.read_text() if target.exists() else None) == old


@pytest.mark.skipif(not hasattr(signal, "pthread_sigmask"), reason="no signal masks")
def test_a_signal_as_the_temporary_file_is_created_cannot_leak_it(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """The signal arrives inside mkstemp: its handler's exception is raised once the file's name is known."""

    def raise_terminated(signum: int, frame: object) -> None:
        raise Terminated(signum)

    real = atomic.tempfile.mkstemp

    def mkstemp_then_signal(*args: object, **kwargs: object) -> tuple[int, str]:
        made = real(*args, **kwargs)  # type: ignore[call-overload]
        os.kill(os.getpid(), signal.SIGTERM)  # without the mask, raised right here: the file would stay
        return made  # type: ignore[no-any-return]

    previous = signal.signal(signal.SIGTERM, raise_terminated)
    try:
        monkeypatch.setattr(atomic.tempfile, "mkstemp", mkstemp_then_signal)
        with pytest.raises(Terminated):
            atomic.write_atomic(tmp_path / "out.toml", "x = 1\n")
    finally:
        signal.signal(signal.SIGTERM, previous)
    assert _leftovers(tmp_path) == []
    assert not (tmp_path / "out.toml").exists()
