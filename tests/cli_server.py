"""``pvhdet <args>`` in a process of its own, without paying the interpreter's imports each time.

Every CLI test runs the command as a separate process, as a user's shell does: a child forked
from a server process that has imported torch, torchvision, Lightning, Hydra and the subcommands'
modules once, and has run nothing else (no tensor operation, no Hydra or logging state). The
child takes the caller's environment, working directory and arguments, reseeds Python's and
NumPy's global generators (a fresh interpreter would), points its stdin at /dev/null and its
stdout and stderr at files, runs ``pvhdet.cli.main`` as the ``pvhdet`` console script does, and
exits with the status a shell would see. That saves the 5-10 s of imports of each of the suite's
~100 CLI calls on a 2-core CPU.

What a forked child cannot stand in for keeps a real interpreter (``run_cli(..., fresh=True)``
or ``subprocess`` directly): Lightning's DDP launcher (it re-executes ``sys.argv``), torchrun and
srun, SIGKILL mid-run, ``python -m pvhdet`` itself.

Protocol: one JSON request per line on the server's stdin (``args``, ``cwd``, ``env``,
``stdout``, ``stderr``: file paths); the server answers ``{"pid": ...}`` when the child starts
and ``{"status": ...}`` (a ``subprocess`` return code: negative for a signal) when it ends.
"""

from __future__ import annotations

import atexit
import contextlib
import importlib
import json
import os
import queue
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import traceback
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def preload() -> None:
    """Import what every subcommand imports (its module and, through it, torch and Lightning)."""
    from pvhdet.cli import COMMANDS

    for command in COMMANDS.values():
        importlib.import_module(command.target.split(":")[0])


def run_child(request: dict) -> None:
    """In the forked child: become ``pvhdet <args>`` started from a shell, run it, exit. Never returns."""
    code = 1
    try:
        os.setpgid(0, 0)  # its own process group, so a timeout kills what it started too
        os.chdir(request["cwd"])
        os.environ.clear()
        os.environ.update(request["env"])
        null = os.open(os.devnull, os.O_RDONLY)
        os.dup2(null, 0)
        for fd, path in ((1, request["stdout"]), (2, request["stderr"])):
            target = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
            os.dup2(target, fd)
            os.close(target)
        random.seed()
        import numpy as np

        np.random.seed()
        import pvhdet.cli

        sys.argv = [pvhdet.cli.__file__, *request["args"]]
        try:
            pvhdet.cli.main(request["args"])
            code = 0
        except SystemExit as exc:  # what the interpreter would make of it
            if exc.code is None or isinstance(exc.code, int):
                code = exc.code or 0
            else:
                print(exc.code, file=sys.stderr)
        except BaseException:
            traceback.print_exc()
        atexit._run_exitfuncs()
    finally:
        for stream in (sys.stdout, sys.stderr):
            with contextlib.suppress(Exception):  # exiting anyway
                stream.flush()
        os._exit(code)


def serve() -> None:
    """The server's loop: one forked child per request line, one at a time."""
    preload()
    replies = sys.stdout
    for line in sys.stdin:
        request = json.loads(line)
        pid = os.fork()
        if pid == 0:
            run_child(request)
        replies.write(json.dumps({"pid": pid}) + "\n")
        replies.flush()
        _, status = os.waitpid(pid, 0)
        replies.write(json.dumps({"status": os.waitstatus_to_exitcode(status)}) + "\n")
        replies.flush()


class CliServer:
    """The client side: starts the server on first use and runs one command at a time."""

    def __init__(self) -> None:
        self.proc: subprocess.Popen | None = None
        self.replies: queue.Queue[str] = queue.Queue()
        self.lock = threading.Lock()
        self.folder = Path(tempfile.mkdtemp(prefix="pvhdet-cli-"))
        atexit.register(self.close)

    def _server(self) -> subprocess.Popen:
        if self.proc is None or self.proc.poll() is not None:
            code = "from tests.cli_server import serve; serve()"
            self.proc = subprocess.Popen([sys.executable, "-c", code], cwd=REPO, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
            self.replies = queue.Queue()
            threading.Thread(target=self._read, args=(self.proc, self.replies), daemon=True).start()
        return self.proc

    @staticmethod
    def _read(proc: subprocess.Popen, replies: queue.Queue) -> None:
        """Forward the server's reply lines; an empty string when it has exited."""
        for line in proc.stdout:
            replies.put(line)
        replies.put("")

    def _reply(self, timeout: float | None) -> dict | None:
        """The server's next reply, or None when ``timeout`` seconds pass first."""
        try:
            line = self.replies.get(timeout=timeout)
        except queue.Empty:
            return None
        if not line:
            raise RuntimeError(f"the CLI test server (pid {self.proc.pid}) exited")
        return json.loads(line)

    def run(self, args: list[str], timeout: float) -> subprocess.CompletedProcess:
        """``pvhdet <args>`` in a forked child, cwd the repository root: its return code and
        output; raises ``subprocess.TimeoutExpired`` (after killing it) when it runs past ``timeout``."""
        with self.lock:
            proc = self._server()
            out, err = self.folder / "stdout", self.folder / "stderr"
            request = {"args": args, "cwd": str(REPO), "env": dict(os.environ), "stdout": str(out), "stderr": str(err)}
            proc.stdin.write(json.dumps(request) + "\n")
            proc.stdin.flush()
            started = self._reply(600)  # the first call waits for the imports
            if started is None:
                raise RuntimeError(f"the CLI test server (pid {proc.pid}) did not start a child within 600 s")
            pid = started["pid"]
            done = self._reply(timeout)
            if done is None:
                os.killpg(pid, signal.SIGKILL)
                self._reply(None)
                raise subprocess.TimeoutExpired(["pvhdet", *args], timeout, out.read_text(), err.read_text())
            return subprocess.CompletedProcess(["pvhdet", *args], done["status"], out.read_text(), err.read_text())

    def close(self) -> None:
        """Stop the server (at interpreter exit) and remove the output files' folder."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.stdin.close()
            self.proc.wait(timeout=60)
        shutil.rmtree(self.folder, ignore_errors=True)
