"""``python -m drl_nav.ros.run_launch``: roslaunch for scripts, with an exit status that tells failure apart.

roslaunch exits 0 whatever its nodes did: a node that dies with a FATAL error and a run that finished
its episodes look the same to a shell.  This command runs roslaunch, passes its output through, and
watches it for the lines roslaunch prints when a node dies ("process has died [pid P, exit code C,
...]") and the nodes' ``[FATAL]`` lines.  It exits 0 only when roslaunch ended with no node failing,
and otherwise 1, with one last line on stderr naming the node, its exit status and its FATAL message;
130 after Ctrl-C, to this command or to roslaunch alone (a node then logs ``NODE: interrupted: ...``, see
:mod:`drl_nav.ros.launch_end`), and 124 after ``--timeout``.  An argument the launch file does not take
(``wrold:=test2``: roslaunch ignores it, and the run goes on with the default world) is refused before
anything starts, naming the nearest one, with status 2.
Relative paths in ``model``, ``out``, ``bag_dir`` and ``world`` are taken from the current directory
(roslaunch alone takes them from ROS_HOME, its nodes' working directory); a shipped model's name
(``model:=generalist/td3``) stays a name where no such path exists here.
"""
from __future__ import annotations

import argparse
import os
import re
import signal
import subprocess
import sys
import threading
import xml.etree.ElementTree as ElementTree
from dataclasses import dataclass, field
from typing import Dict, List, Optional

from ..checkpoint_paths import shipped_model_dir
from ..config import suggest_key

PACKAGE = "drl_nav"
DIED = re.compile(r"process has died \[pid \d+, exit code (-?\d+)")
NAMED_DIED = re.compile(r"\[([^\]\s]+)\] process has died \[pid \d+, exit code (-?\d+)")
REQUIRED_DIED = re.compile(r"REQUIRED process \[([^\]\s]+)\] has died!")
FATAL = re.compile(r"\[FATAL\](?: \[[^\]]*\])?:? (.*)")
INTERRUPTED = re.compile(r"\]: ([^\s:]+): interrupted: ")
ANSI = re.compile(r"\x1b\[[0-9;]*[A-Za-z]|\x1b\][^\x07]*\x07")
EXIT_INTERRUPTED = 130
EXIT_TIMEOUT = 124
EXIT_USAGE = 2


def node_of(process_name: str) -> str:
    """``agent_node`` from roslaunch's process name ``agent_node-3``."""
    return re.sub(r"-\d+$", "", process_name)


@dataclass
class LaunchWatch:
    """What the output of one roslaunch said about its nodes."""

    exit_codes: Dict[str, int] = field(default_factory=dict)
    """Process name (``agent_node-3``) -> exit status of each node that died while the launch ran."""
    fatal: List[str] = field(default_factory=list)
    """The text of every ``[FATAL]`` line, in order."""
    interrupted: List[str] = field(default_factory=list)
    """Nodes that logged ``NODE: interrupted: ...``: Ctrl-C cut their work short (their status 130 is no failure)."""
    _required: Optional[str] = None

    def feed(self, line: str) -> None:
        line = ANSI.sub("", line)
        match = NAMED_DIED.search(line)
        if match:
            self.exit_codes[match.group(1)] = int(match.group(2))
            return
        match = REQUIRED_DIED.search(line)
        if match:
            self._required = match.group(1)  # its exit status follows on the next line
            return
        match = DIED.search(line)
        if match and self._required is not None:
            self.exit_codes[self._required] = int(match.group(1))
            self._required = None
            return
        match = FATAL.search(line)
        if match:
            self.fatal.append(match.group(1).strip())
            return
        match = INTERRUPTED.search(line)
        if match:
            self.interrupted.append(match.group(1))

    def failure(self) -> Optional[str]:
        """One line naming the first failed node, its status and FATAL message; None when none failed."""
        for process, code in self.exit_codes.items():
            node = node_of(process)
            if code == 0 or (code == EXIT_INTERRUPTED and node in self.interrupted):
                continue
            messages = [m for m in self.fatal if m.startswith(node + ":")] or self.fatal
            reason = (": " + messages[0]) if messages else ""
            return "%s exited with status %d%s" % (node, code, reason)
        if self.fatal:
            return "a node logged FATAL: %s" % self.fatal[0]
        return None


PATH_ARGS = ("model", "out", "bag_dir", "world")
"""Launch arguments that name files: a relative one is made absolute here (roslaunch's nodes run in ROS_HOME)."""


def absolute_path_args(launch_args: List[str], cwd: str) -> List[str]:
    """``model:=models/td3`` -> ``model:=/abs/models/td3`` (relative to ``cwd``); ``world:=test2`` (a name) stays.

    ``out`` and ``bag_dir`` are always paths; ``world`` only when it names an existing file; ``model`` unless
    it names a shipped model (``generalist/td3``) and no such path exists here.
    """
    out = []
    for arg in launch_args:
        name, sep, value = arg.partition(":=")
        if sep and name in PATH_ARGS and value:
            path = os.path.expanduser(value)
            if not os.path.isabs(path) and _is_local_path(name, os.path.join(cwd, path), value):
                arg = "%s:=%s" % (name, os.path.normpath(os.path.join(cwd, path)))
        out.append(arg)
    return out


def _is_local_path(name: str, path: str, value: str) -> bool:
    """Whether launch argument ``name``'s ``value`` (``path`` from here) is a path rather than a name."""
    if name == "world":
        return os.path.isfile(path)
    if name == "model":
        return os.path.exists(path) or not os.path.isdir(shipped_model_dir(value))
    return True


def launch_arg_names(path: str) -> List[str]:
    """The arguments a launch file takes: its ``<arg>`` tags outside ``<include>`` (a group shares the file's)."""
    names: List[str] = []

    def collect(element) -> None:
        for child in element:
            if child.tag == "arg" and "name" in child.attrib:
                names.append(child.attrib["name"])
            elif child.tag != "include":
                collect(child)

    collect(ElementTree.parse(path).getroot())
    return names


def unknown_arg_error(target: str, launch_args: List[str]) -> Optional[str]:
    """The line refusing the first ``name:=value`` that ``target`` takes no argument ``name`` for; else None.

    roslaunch itself drops such an argument without a word, so a typo runs the launch file's default. A
    launch file that cannot be found or read is left to roslaunch to report.
    """
    import roslaunch.core
    import roslaunch.rlutil

    try:
        path = target if os.sep in target or os.path.isfile(target) else \
            roslaunch.rlutil.resolve_launch_arguments([PACKAGE, target])[0]
        known = launch_arg_names(path)
    except (OSError, ElementTree.ParseError, roslaunch.core.RLException, IndexError):
        return None
    for arg in launch_args:
        name, sep, _ = arg.partition(":=")
        if sep and not name.startswith("_") and name not in known:
            return "%s has no argument '%s'%s; its arguments: %s" % (
                os.path.basename(target), name, suggest_key(name, known), ", ".join(sorted(known)))
    return None


def roslaunch_command(target: str, launch_args: List[str]) -> List[str]:
    """``roslaunch --screen drl_nav FILE args`` for a file of this package, ``roslaunch --screen PATH args``."""
    if os.sep in target or os.path.isfile(target):
        return ["roslaunch", "--screen", target] + launch_args
    return ["roslaunch", "--screen", PACKAGE, target] + launch_args


def run(target: str, launch_args: List[str], timeout: Optional[float] = None) -> int:
    """Run the launch to its end; return 0, 1 (a node failed), 2 (an unknown argument), 124 (timeout) or 130
    (interrupted)."""
    unknown = unknown_arg_error(target, launch_args)
    if unknown is not None:
        print("run_launch: %s" % unknown, file=sys.stderr)
        return EXIT_USAGE
    launch_args = absolute_path_args(launch_args, os.getcwd())
    process = subprocess.Popen(roslaunch_command(target, launch_args), stdout=subprocess.PIPE,
                               stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL)
    watch = LaunchWatch()
    timed_out = threading.Event()

    def stop_on_timeout() -> None:
        timed_out.set()
        process.send_signal(signal.SIGINT)

    timer = threading.Timer(timeout, stop_on_timeout) if timeout else None
    if timer is not None:
        timer.daemon = True
        timer.start()
    interrupted = False
    while True:
        try:
            raw = process.stdout.readline()
            if not raw:
                break
            line = raw.decode(errors="replace")
            sys.stdout.write(line)
            sys.stdout.flush()
            watch.feed(line)
        except KeyboardInterrupt:  # Ctrl-C reaches roslaunch too; a SIGINT to this process alone is passed on
            interrupted = True
            if process.poll() is None:
                process.send_signal(signal.SIGINT)
    code = process.wait()
    if timer is not None:
        timer.cancel()
    name = os.path.basename(target)
    failure = watch.failure()
    if failure is not None:
        print("run_launch: %s failed: %s" % (name, failure), file=sys.stderr)
        return 1
    if code != 0:
        print("run_launch: %s failed: roslaunch exited with status %d (see its output above)" % (name, code),
              file=sys.stderr)
        return 1
    if timed_out.is_set():
        print("run_launch: %s stopped after the %.0f s timeout" % (name, timeout), file=sys.stderr)
        return EXIT_TIMEOUT
    if interrupted or watch.interrupted:
        print("run_launch: %s interrupted" % name, file=sys.stderr)
        return EXIT_INTERRUPTED
    return 0


def main(argv: Optional[List[str]] = None) -> None:
    """``python -m drl_nav.ros.run_launch [--timeout S] FILE [arg:=value ...]``; FILE: test.launch or a path."""
    parser = argparse.ArgumentParser(
        prog="python -m drl_nav.ros.run_launch", description=__doc__.split("\n\n")[0],
        epilog="example: python -m drl_nav.ros.run_launch test.launch world:=test2 episodes:=5")
    parser.add_argument("--timeout", type=float, default=None,
                        help="wall seconds; then the launch is interrupted and the exit status is 124")
    parser.add_argument("launch_file", help="a launch file of drl_nav (test.launch) or a path to one")
    parser.add_argument("args", nargs="*", help="launch arguments, name:=value")
    args = parser.parse_args(argv)
    sys.exit(run(args.launch_file, args.args, args.timeout))


if __name__ == "__main__":
    main()
