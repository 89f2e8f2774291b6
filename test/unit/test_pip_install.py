"""``pip install .`` gives a working package: dependencies, worlds, models, messages and the ray caster.

The wheel is built (``pip wheel --no-deps --no-build-isolation``) from a copy of the checkout, so that
the build leaves nothing in the working tree; the installed-package tests install it into a
directory and run ``python -m drl_nav`` with no checkout, devel space or catkin variables in sight.
catkin's own reading of setup.py is checked too.
"""
from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile

import pytest

from drl_nav.package_files import SHIPPED_DIRS
from ros_fixtures import REPO_ROOT

BUILD_INPUTS = ("setup.py", "pyproject.toml", "package.xml", "MANIFEST.in", "README.md", "requirements.txt",
                "src") + SHIPPED_DIRS
INTERROGATE = "/usr/share/catkin/cmake/interrogate_setup_dot_py.py"
ROS_VARIABLES = ("PYTHONPATH", "CMAKE_PREFIX_PATH", "LD_LIBRARY_PATH", "ROS_PACKAGE_PATH", "DRL_NAV_WORLDS",
                 "DRL_NAV_RAYCAST_LIB", "DRL_NAV_MSG_DIR", "DRL_NAV_PURE_PYTHON")


def build_wheel(out_dir, extra_env=None):
    """The wheel of a copy of the checkout's build inputs (``extra_env``: e.g. another compiler)."""
    source = out_dir / "source"
    for name in BUILD_INPUTS:
        origin = REPO_ROOT / name
        if origin.is_dir():
            shutil.copytree(str(origin), str(source / name), ignore=shutil.ignore_patterns("__pycache__", "*.so"))
        else:
            source.mkdir(parents=True, exist_ok=True)
            shutil.copy2(str(origin), str(source / name))
    env = dict(os.environ, **(extra_env or {}))
    result = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                             "-w", str(out_dir / "dist"), str(source)],
                            env=env, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    wheels = list((out_dir / "dist").glob("drl_nav-*.whl"))
    assert len(wheels) == 1, wheels
    return wheels[0]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    return build_wheel(tmp_path_factory.mktemp("wheel"))


def wheel_names(path) -> set:
    with zipfile.ZipFile(str(path)) as archive:
        return set(archive.namelist())


def wheel_metadata(path) -> str:
    with zipfile.ZipFile(str(path)) as archive:
        name = next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))
        return archive.read(name).decode()


def install(wheel_path, target):
    result = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(target),
                             str(wheel_path)], capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stderr[-3000:]


def run_installed(site, cwd, *args, timeout=300):
    """``python *args`` seeing the installed package and the venv's libraries, but no checkout or ROS."""
    env = {key: value for key, value in os.environ.items() if key not in ROS_VARIABLES}
    env["PYTHONPATH"] = str(site)
    result = subprocess.run([sys.executable] + [str(a) for a in args], cwd=str(cwd), env=env,
                            capture_output=True, text=True, timeout=timeout)
    assert result.returncode == 0, result.stdout[-2000:] + result.stderr[-3000:]
    return result.stdout


def test_wheel_holds_the_core_worlds_models_messages_and_ray_caster(wheel):
    names = wheel_names(wheel)
    for path in ("drl_nav/cli.py", "drl_nav/sim/world.py", "drl_nav/env/nav_env.py", "drl_nav/agents/td3.py",
                 "drl_nav/eval/evaluate.py", "drl_nav/eval/episodes/runner.py", "drl_nav/eval/metrics/aggregate.py",
                 "drl_nav/eval/outputs/report.py", "drl_nav/eval/suites/barn.py", "drl_nav/env/gym_env.py",
                 "drl_nav/sim/libdrl_nav_raycast.so", "drl_nav/share/msg/NavState.msg",
                 "drl_nav/share/config/fast.yaml", "drl_nav/share/data/barn/barn_static_250.tar.xz"):
        assert path in names, path
    for world in ("train", "test1", "test2", "test3"):
        assert {"drl_nav/share/worlds/%s.yaml" % world, "drl_nav/share/worlds/%s.pgm" % world} <= names
    for agent in ("td3", "gru_td3", "gru_attention_td3"):
        assert "drl_nav/share/models/%s/checkpoints/best.pt" % agent in names
        assert "drl_nav/share/models/%s/log.csv" % agent in names
    assert not [n for n in names if "toy_env" in n or n.startswith("test/") or "__pycache__" in n]


def test_wheel_declares_its_dependencies_and_console_script(wheel):
    metadata = wheel_metadata(wheel)
    required = {line.split(":", 1)[1].strip().split(">")[0].split(";")[0].strip()
                for line in metadata.splitlines() if line.startswith("Requires-Dist:") and "extra ==" not in line}
    assert {"numpy", "pyyaml", "opencv-python-headless", "matplotlib", "rosbags", "torch", "tensorboard"} <= required
    assert "gymnasium" not in required  # optional: drl_nav[gym]
    with zipfile.ZipFile(str(wheel)) as archive:
        entry_points = archive.read(next(n for n in archive.namelist() if n.endswith("entry_points.txt"))).decode()
    assert "drl_nav = drl_nav.cli:main" in entry_points


@pytest.mark.skipif(not os.path.isfile(INTERROGATE), reason="catkin is not installed")
def test_catkin_reads_the_same_packages_as_before(tmp_path):
    """catkin_python_setup() sees the catkin_pkg arguments only (no pip-only extras in its devel space)."""
    out = tmp_path / "setup_py.cmake"
    result = subprocess.run([sys.executable, INTERROGATE, "drl_nav", str(REPO_ROOT / "setup.py"), str(out)],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 0 and "not supported" not in result.stderr, result.stderr
    text = out.read_text()
    assert 'set(drl_nav_SETUP_PY_PACKAGES "drl_nav")' in text
    assert 'set(drl_nav_SETUP_PY_PACKAGE_DIRS "src/drl_nav")' in text
    assert 'set(drl_nav_SETUP_PY_VERSION "0.1.0")' in text


@pytest.mark.slow
def test_installed_package_lists_worlds_trains_and_evaluates(wheel, tmp_path):
    site = tmp_path / "site"
    install(wheel, site)
    work = tmp_path / "work"
    work.mkdir()
    package = site / "drl_nav"
    listing = run_installed(site, work, "-m", "drl_nav", "worlds", "list")
    assert "test1" in listing and str(package / "share" / "worlds" / "test1.yaml") in listing
    probe = ("import os; from drl_nav.sim._raycast_c import cast_function; from drl_nav.cli import shipped_models; "
             "from drl_nav.agents.bench import FAST_RECIPE; "
             "from drl_nav.eval.suites.barn_worlds import default_barn_source; "
             "print(cast_function() is not None, os.path.isfile(FAST_RECIPE) and os.path.isfile(default_barn_source()),"
             " ','.join(shipped_models()))")
    compiled, found, models = run_installed(site, work, "-c", probe).split()
    assert compiled == "True" and found == "True"
    assert models.split(",")[0] == str(package / "share" / "models" / "td3")
    recipe = work / "recipe.yaml"
    recipe.write_text("trainer:\n  eval_episodes: 1\n  select_episodes: 1\nagent:\n  start_steps: 50\n")
    run_installed(site, work, "-m", "drl_nav", "train", "--agent", "td3", "--epochs", 1, "--epoch-steps", 100,
                  "--out", work / "run", "--config", recipe, "--no-progress")
    assert (work / "run" / "checkpoints" / "best.pt").is_file()
    run_installed(site, work, "-m", "drl_nav", "evaluate", "--model", models.split(",")[0], "--model",
                  work / "run", "--world", "test1", "--episodes", 2, "--jobs", 1, "--no-progress", "--record-bags",
                  "--out", work / "eval")
    assert (work / "eval" / "metrics.json").is_file() and list((work / "eval" / "bags").rglob("*.bag"))


@pytest.mark.slow
def test_without_a_compiler_the_install_ray_casts_with_numpy(tmp_path):
    wheel_path = build_wheel(tmp_path / "build", extra_env={"CC": "false", "LDSHARED": "false"})
    assert "drl_nav/sim/libdrl_nav_raycast.so" not in wheel_names(wheel_path)
    site = tmp_path / "site"
    install(wheel_path, site)
    probe = ("from drl_nav.sim._raycast_c import cast_function; from drl_nav.env import NavEnv; "
             "env = NavEnv.from_world('test1', seed=0); env.reset(); "
             "print(cast_function() is None, env.step([0.0, 0.0])[0].shape[0])")
    assert run_installed(site, tmp_path, "-c", probe).split() == ["True", "24"]
