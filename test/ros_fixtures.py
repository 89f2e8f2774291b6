"""A real roscore on a free port, and the ROS processes a test starts against it.

Used through the ``roscore`` fixture of ``test/conftest.py``::

    @pytest.mark.ros
    def test_world_publishes_scan(roscore):
        roscore.launch("world.launch", {"world": "empty"})
        roscore.wait_for_topic("/scan")
        scan = roscore.echo_once("/scan")
        assert len(scan["ranges"]) == 360

Everything runs as a subprocess with :attr:`RosCore.env`: the test process never calls
``rospy.init_node`` (that can happen once per process, and each test gets its own master).
Teardown interrupts every launched process group (SIGINT, as Ctrl-C would), waits for roslaunch
to stop its nodes, then kills what is left.
"""
from __future__ import annotations

import os
import re
import shutil
import signal
import socket
import subprocess
import time
from pathlib import Path
from typing import Dict, List, Mapping, Optional, Sequence, Tuple, Union

import yaml

REPO_ROOT = Path(__file__).resolve().parent.parent
SRC_DIR = REPO_ROOT / "src"
PACKAGE = "drl_nav"

#: s to wait for roscore to answer and register /rosout.
MASTER_START_TIMEOUT = 30.0
#: s roslaunch gets after SIGINT; it gives its own nodes 15 s before escalating to SIGTERM.
STOP_TIMEOUT = 20.0

Args = Union[None, Mapping[str, object], Sequence[str]]
#: A line of rosmaster's master.log on a topic registration: ``+PUB [/r1/cmd_vel] /agent_node http://...``.
REGISTRATION = re.compile(r"\+(PUB|SUB) \[(\S+)\] (\S+) ")


def find_free_port() -> int:
    """Return a TCP port on 127.0.0.1 that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def devel_space_problem() -> Optional[str]:
    """Why ROS integration tests cannot run here, or None when they can.

    They need Debian's ROS tools and a sourced devel space of the built workspace, as
    ``make test`` provides (``source .catkin_ws/devel/setup.bash``).
    """
    hint = "run `make test`, or `make setup` then `source .catkin_ws/devel/setup.bash`"
    for tool in ("roscore", "roslaunch", "rospack"):
        if shutil.which(tool) is None:
            return "`%s` is not on PATH (%s)" % (tool, hint)
    found = subprocess.run(["rospack", "find", PACKAGE], capture_output=True, text=True)
    if found.returncode != 0:
        return "`rospack find %s` fails: the catkin devel space is not sourced (%s)" % (PACKAGE, hint)
    if not any(Path(p, PACKAGE, "msg", "__init__.py").is_file() for p in _pythonpath()):
        return "the generated %s.msg is not on PYTHONPATH (%s)" % (PACKAGE, hint)
    return None


def _pythonpath() -> List[str]:
    return [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]


def _process_table() -> Dict[int, tuple]:
    """pid -> (parent pid, start time in clock ticks) of every process, from Linux /proc."""
    table = {}
    for entry in os.listdir("/proc"):
        if not entry.isdigit():
            continue
        try:
            with open("/proc/%s/stat" % entry) as stat:
                # The command name (field 2) may contain spaces; the other fields follow its last ')'.
                fields = stat.read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        table[int(entry)] = (int(fields[1]), int(fields[19]))
    return table


def descendants(pid: int) -> Dict[int, int]:
    """pid -> start time of every process below ``pid``; roslaunch puts each node in its own session."""
    table = _process_table()
    children: Dict[int, List[int]] = {}
    for child, (parent, _) in table.items():
        children.setdefault(parent, []).append(child)
    found = {}
    frontier = [pid]
    while frontier:
        for child in children.get(frontier.pop(), []):
            found[child] = table[child][1]
            frontier.append(child)
    return found


def _kill_if_same_process(pid: int, start_time: int) -> None:
    """SIGKILL ``pid`` unless it has exited (its id may since belong to another process)."""
    current = _process_table().get(pid)
    if current is not None and current[1] == start_time:
        try:
            os.kill(pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def _signal_group(pgid: int, sig: int) -> None:
    try:
        os.killpg(pgid, sig)
    except (ProcessLookupError, PermissionError):
        pass


class RosProcess:
    """One command started by :meth:`RosCore.launch`, in its own process group, output in a log file."""

    def __init__(self, name: str, cmd: List[str], env: Mapping[str, str], log_path: Path, cwd: Path):
        self.name = name
        self.cmd = cmd
        self.log_path = log_path
        self._log = open(log_path, "wb")
        self.popen = subprocess.Popen(
            cmd, env=dict(env), cwd=str(cwd), stdin=subprocess.DEVNULL, stdout=self._log,
            stderr=subprocess.STDOUT, start_new_session=True,
        )

    @property
    def pid(self) -> int:
        return self.popen.pid

    def is_running(self) -> bool:
        return self.popen.poll() is None

    def output(self) -> str:
        """Everything the process wrote to stdout and stderr so far."""
        return self.log_path.read_text(errors="replace")

    def wait(self, timeout: float) -> int:
        """Wait for the process to exit by itself; return its exit status."""
        return self.popen.wait(timeout=timeout)

    def stop(self, timeout: float = STOP_TIMEOUT) -> Optional[int]:
        """SIGINT the process group, wait ``timeout`` s, then SIGKILL it and any descendant left over."""
        if self.is_running():
            below = descendants(self.pid)
            _signal_group(self.pid, signal.SIGINT)
            try:
                self.popen.wait(timeout=timeout)
            except subprocess.TimeoutExpired:
                pass
            _signal_group(self.pid, signal.SIGKILL)
            for pid, start_time in below.items():
                _kill_if_same_process(pid, start_time)
            self.popen.wait()
        if not self._log.closed:
            self._log.close()
        return self.popen.returncode

    def __repr__(self) -> str:
        state = "running" if self.is_running() else "exited %s" % self.popen.returncode
        return "<RosProcess %s pid=%d %s: %s>" % (self.name, self.pid, state, " ".join(self.cmd))


class RosCore:
    """A ``roscore`` on a free port plus the processes launched against it.

    Attributes:
        uri: ``ROS_MASTER_URI`` of this master, e.g. ``http://127.0.0.1:40123``.
        port: its TCP port.
        env: environment for child processes: this process's (with the devel space) plus
            ROS_MASTER_URI, ROS_IP, and ROS_HOME / ROS_LOG_DIR inside the test's tmp dir.
        log_dir: where roscore, roslaunch and the launched commands write their logs.
        processes: everything :meth:`launch` started, stopped by :meth:`shutdown`.
    """

    def __init__(self, work_dir: Path):
        self.work_dir = Path(work_dir)
        self.log_dir = self.work_dir / "log"
        self.log_dir.mkdir(parents=True, exist_ok=True)
        self.port = find_free_port()
        self.uri = "http://127.0.0.1:%d" % self.port
        self.env = dict(os.environ)
        self.env.update(
            ROS_MASTER_URI=self.uri,
            ROS_IP="127.0.0.1",
            ROS_HOME=str(self.work_dir),
            ROS_LOG_DIR=str(self.log_dir),
            PYTHONUNBUFFERED="1",
        )
        self.env.pop("ROS_HOSTNAME", None)  # ROS_HOSTNAME would win over ROS_IP
        self.processes: List[RosProcess] = []
        self._master = None
        self._core = self._start("roscore", ["roscore", "-p", str(self.port)])

    @classmethod
    def start(cls, work_dir: Path, timeout: float = MASTER_START_TIMEOUT) -> RosCore:
        """Start roscore and return once the master answers and /rosout is registered."""
        core = cls(work_dir)
        try:
            core._wait_until_ready(timeout)
        except BaseException:
            core.shutdown()
            raise
        return core

    @property
    def master(self):
        """A ``rosgraph.Master`` client of this master (getPublishedTopics, lookupService, getParam...)."""
        if self._master is None:
            import rosgraph

            self._master = rosgraph.Master("/pytest", master_uri=self.uri)
        return self._master

    def launch(self, target: Union[str, Sequence[str]], args: Args = None,
               name: Optional[str] = None) -> RosProcess:
        """Start ``target`` against this master and return the running process.

        ``target`` is one of:
          * a launch file of this package, ``"world.launch"`` -> ``roslaunch --screen drl_nav world.launch``,
            or a path to one; ``args`` as a mapping become ``key:=value``;
          * a node type of this package, ``"world_node"`` -> ``rosrun drl_nav world_node``; ``args``
            as a mapping become private parameters ``_key:=value``;
          * a full command as a list, ``["rostopic", "pub", ...]``; ``args`` are appended.
        ``args`` given as a list of strings are appended unchanged (remappings, ``__name:=...``).
        """
        if isinstance(target, str) and target.endswith((".launch", ".xml", ".test")):
            launch_file = [target] if os.sep in target else [PACKAGE, target]
            cmd = ["roslaunch", "--screen"] + launch_file + _format_args(args, prefix="")
            label = Path(target).stem
        elif isinstance(target, str):
            cmd = ["rosrun", PACKAGE, target] + _format_args(args, prefix="_")
            label = target
        else:
            cmd = list(target) + _format_args(args, prefix="")
            label = Path(cmd[0]).name
        process = self._start(name or label, cmd)
        self.processes.append(process)
        return process

    def run(self, cmd: Sequence[str], timeout: float = 30.0,
            check: bool = True) -> subprocess.CompletedProcess:
        """Run a short command (``rosparam get``, ``rosservice list``, a client script) to completion."""
        return subprocess.run(
            list(cmd), env=self.env, cwd=str(REPO_ROOT), stdin=subprocess.DEVNULL, capture_output=True,
            text=True, timeout=timeout, check=check,
        )

    def wait_for_topic(self, topic: str, timeout: float = 30.0) -> str:
        """Wait until someone publishes ``topic``; return its type, e.g. ``sensor_msgs/LaserScan``."""
        def published():
            return dict(self.master.getPublishedTopics("")).get(topic)

        return self._poll(published, timeout, "topic %s to be published" % topic)

    def wait_for_service(self, service: str, timeout: float = 30.0) -> str:
        """Wait until ``service`` is advertised; return its ``rosrpc://`` URI."""
        def advertised():
            try:
                return self.master.lookupService(service)
            except Exception:  # rosgraph.MasterError: not (yet) registered
                return None

        return self._poll(advertised, timeout, "service %s" % service)

    def wait_for_node(self, node: str, timeout: float = 30.0) -> str:
        """Wait until ``node`` (a full name, ``/world_node``) has registered; return its XML-RPC URI."""
        def registered():
            try:
                return self.master.lookupNode(node)
            except Exception:
                return None

        return self._poll(registered, timeout, "node %s" % node)

    def echo_once(self, topic: str, timeout: float = 30.0) -> dict:
        """The next message on ``topic`` as a dict (``rostopic echo -n 1``, parsed as YAML)."""
        result = self.run(["rostopic", "echo", "-n", "1", topic], timeout=timeout, check=False)
        if result.returncode != 0:
            raise AssertionError("rostopic echo %s failed:\n%s%s" % (topic, result.stdout, result.stderr))
        return yaml.safe_load(result.stdout.split("\n---", 1)[0])

    def topic_registrations(self) -> List[Tuple[str, str, str]]:
        """Every topic registration the master has seen so far, ``("PUB" | "SUB", topic, node)``, in order.

        Read from the master's own log (``master.log``), so it includes nodes that have exited since: it tells
        which names a short run used after the run has ended, which a look at the live graph cannot.
        """
        master_log = self.log_dir / str(self.master.getParam("/run_id")) / "master.log"
        return [match.groups() for match in REGISTRATION.finditer(master_log.read_text(errors="replace"))]

    def call_service(self, service: str, request: Optional[Mapping[str, object]] = None,
                     timeout: float = 30.0) -> dict:
        """Call ``service`` with the fields in ``request``; return the response as a dict.

        Uses ``rosservice call``, so the service type need not be importable in this process.
        """
        request_yaml = yaml.safe_dump(dict(request or {}), default_flow_style=True).strip()
        result = self.run(["rosservice", "call", service, request_yaml], timeout=timeout, check=False)
        if result.returncode != 0:
            raise AssertionError("rosservice call %s %s failed:\n%s%s"
                                 % (service, request_yaml, result.stdout, result.stderr))
        return yaml.safe_load(result.stdout) or {}

    def logs(self, tail_chars: int = 4000) -> str:
        """The end of every process's output, for assertion messages."""
        parts = []
        for process in [self._core] + self.processes:
            parts.append("----- %r\n%s" % (process, process.output()[-tail_chars:]))
        return "\n".join(parts)

    def shutdown(self) -> None:
        """Stop the launched processes (newest first), then roscore."""
        for process in reversed(self.processes):
            process.stop()
        self._core.stop()

    def _start(self, name: str, cmd: List[str]) -> RosProcess:
        # Numbered so that two launches of one file keep separate logs.
        log_path = self.log_dir / ("%02d-%s.out" % (len(self.processes), name))
        return RosProcess(name, cmd, self.env, log_path, cwd=REPO_ROOT)

    def _wait_until_ready(self, timeout: float) -> None:
        # /run_id is set by roscore after the master is up; a roslaunch started before that would set
        # its own and roscore would then refuse it ("run_id on parameter server does not match").
        def ready():
            try:
                self.master.getPid()
                self.master.getParam("/run_id")
                self.master.lookupNode("/rosout")
                return True
            except Exception:  # connection refused, or not registered yet
                return None

        self._poll(ready, timeout, "roscore on %s" % self.uri)

    def _poll(self, probe, timeout: float, what: str):
        deadline = time.monotonic() + timeout
        while True:
            if not self._core.is_running():
                raise RuntimeError("roscore exited while waiting for %s\n%s" % (what, self.logs()))
            value = probe()
            if value:
                return value
            if time.monotonic() > deadline:
                raise TimeoutError("timed out after %.0f s waiting for %s\n%s" % (timeout, what, self.logs()))
            time.sleep(0.1)


def _format_args(args: Args, prefix: str) -> List[str]:
    if args is None:
        return []
    if isinstance(args, Mapping):
        return ["%s%s:=%s" % (prefix, key, _format_value(value)) for key, value in args.items()]
    return [str(arg) for arg in args]


def _format_value(value: object) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)
