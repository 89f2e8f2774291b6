"""Start a private roscore and roslaunch files from Python (for the demo and benchmarks, not for tests)."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import tempfile
import time
from typing import Dict, List, Optional


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


class PrivateRosMaster:
    """A roscore on a free port; processes started through it see it as their master.

    Use as a context manager: everything it started is interrupted (SIGINT) on exit.
    """

    def __init__(self, log_dir: Optional[str] = None) -> None:
        self.port = free_port()
        self.uri = "http://127.0.0.1:%d" % self.port
        self.log_dir = log_dir or tempfile.mkdtemp(prefix="drl_nav_ros_")
        self.env: Dict[str, str] = dict(os.environ)
        self.env.update(ROS_MASTER_URI=self.uri, ROS_IP="127.0.0.1", ROS_HOME=self.log_dir,
                        ROS_LOG_DIR=self.log_dir, PYTHONUNBUFFERED="1")
        self.env.pop("ROS_HOSTNAME", None)
        self._processes: List[subprocess.Popen] = []

    def __enter__(self) -> PrivateRosMaster:
        self.start(["roscore", "-p", str(self.port)], "roscore")
        self._wait_for_master()
        os.environ.update(ROS_MASTER_URI=self.uri, ROS_IP="127.0.0.1")
        return self

    def __exit__(self, *exc) -> None:
        self.shutdown()

    def start(self, cmd: List[str], name: str) -> subprocess.Popen:
        log = open(os.path.join(self.log_dir, "%s.log" % name), "w")
        process = subprocess.Popen(cmd, env=self.env, stdout=log, stderr=subprocess.STDOUT,
                                   stdin=subprocess.DEVNULL, start_new_session=True)
        self._processes.append(process)
        return process

    def launch(self, launch_file: str, args: Dict[str, object]) -> subprocess.Popen:
        cmd = ["roslaunch", "--screen", "drl_nav", launch_file] + ["%s:=%s" % kv for kv in args.items()]
        return self.start(cmd, os.path.splitext(launch_file)[0])

    def log_path(self, name: str) -> str:
        """The file that holds the output of the process started as ``name``."""
        return os.path.join(self.log_dir, "%s.log" % name)

    def log(self, name: str) -> str:
        path = self.log_path(name)
        return open(path, errors="replace").read() if os.path.exists(path) else ""

    def _wait_for_master(self, timeout: float = 30.0) -> None:
        import rosgraph

        master = rosgraph.Master("/drl_nav_launcher", master_uri=self.uri)
        deadline = time.time() + timeout
        while time.time() < deadline:
            try:
                master.getParam("/run_id")
                return
            except Exception:  # noqa: BLE001 - not up yet
                time.sleep(0.2)
        raise RuntimeError("roscore on port %d did not start; see %s" % (self.port, self.log_dir))

    def shutdown(self) -> None:
        for process in reversed(self._processes):
            if process.poll() is None:
                try:
                    os.killpg(process.pid, signal.SIGINT)
                except ProcessLookupError:
                    continue
        deadline = time.time() + 20
        for process in reversed(self._processes):
            try:
                process.wait(timeout=max(0.1, deadline - time.time()))
            except subprocess.TimeoutExpired:
                os.killpg(process.pid, signal.SIGKILL)
                process.wait()
