"""Python package of drl_nav, built two ways; do not run directly.

* catkin (``make setup``: catkin_python_setup() in CMakeLists.txt) reads the packages and the version
  from package.xml through catkin_pkg, as every catkin package does.  CMake builds the ray caster
  (``libdrl_nav_raycast.so``) and installs worlds/, models/ and msg/ to ``share/drl_nav/``.
* pip (``pip install .``, ``pip wheel .``) builds a plain Python package of the core: dependencies
  declared, worlds/, models/, msg/, config/ and data/ copied into it as ``drl_nav/share/`` (see
  drl_nav.package_files),
  and the compiled library (ray casting, movers, distance fields) built beside ``drl_nav/sim/_raycast_c.py``.
  Without a C compiler the install still succeeds and the numpy paths run (same results, slower).
"""
import os
import re
import shutil

from setuptools import Extension, find_packages, setup
from setuptools.command.build_ext import build_ext
from setuptools.command.build_py import build_py

HERE = os.path.dirname(os.path.abspath(__file__))
SHIPPED_DIRS = ("worlds", "models", "msg", "config", "data")  # = drl_nav.package_files.SHIPPED_DIRS
RAYCAST_LIBRARY = "libdrl_nav_raycast.so"  # = drl_nav.sim._raycast_c.LIBRARY_NAME


def built_by_catkin() -> bool:
    """catkin's interrogation of this file (devel space) or its ``setup.py install`` (install space)."""
    interrogated = "_create_mock_setup_function" in getattr(setup, "__qualname__", "")  # catkin replaced setup()
    return interrogated or "CATKIN_BINARY_DIR" in os.environ


def package_xml_version() -> str:
    with open(os.path.join(HERE, "package.xml")) as stream:
        return re.search(r"<version>\s*([^<\s]+)\s*</version>", stream.read()).group(1)


class BuildPyWithData(build_py):
    """Also copies the checkout's shipped directories into the built package as drl_nav/share/."""

    def run(self) -> None:
        super().run()
        for name in SHIPPED_DIRS:
            source = os.path.join(HERE, name)
            target = os.path.join(self.build_lib, "drl_nav", "share", name)
            if os.path.isdir(source):
                if os.path.isdir(target):
                    shutil.rmtree(target)
                shutil.copytree(source, target, ignore=shutil.ignore_patterns("*.pyc", "__pycache__"))


class BuildRaycastLibrary(build_ext):
    """The ray caster as the plain shared library ``_raycast_c`` loads with ctypes (no Python module)."""

    def get_ext_filename(self, ext_name: str) -> str:
        return os.path.join(*ext_name.split(".")[:-1], RAYCAST_LIBRARY)

    def get_export_symbols(self, ext: Extension) -> list:
        return []  # not a Python extension: no PyInit_ symbol

    def run(self) -> None:
        try:
            super().run()
        except Exception as error:  # no compiler, no headers: the numpy path still works
            self.warn("ray caster not compiled (%s); drl_nav will ray cast with numpy" % error)


RAYCAST = Extension(
    "drl_nav.sim._drl_nav_raycast",
    sources=["src/drl_nav/sim/raycast.c", "src/drl_nav/sim/shortest_path.c"],
    # As CMakeLists.txt: C99 and no fused multiply-add, so the ranges round as the numpy path's do.
    extra_compile_args=["-std=c99", "-O2", "-ffp-contract=off"],
)

INSTALL_REQUIRES = [
    "numpy>=1.21",
    "pyyaml>=5.3",
    "opencv-python-headless>=4.5",
    "matplotlib>=3.5",
    "rosbags>=0.9.19",
    "torch>=2.0",
    "tensorboard>=2.10",
]


def pip_setup_arguments() -> dict:
    return dict(
        name="drl_nav",
        version=package_xml_version(),
        description="Deep-RL mapless navigation (TD3, GRU-TD3, GRU-Attention TD3) with an occupancy-map simulator",
        license="BSD",
        packages=find_packages("src"),
        package_dir={"": "src"},
        python_requires=">=3.8",  # the syntax; docs/platforms.md says what is tested where
        install_requires=INSTALL_REQUIRES,
        extras_require={"gym": ["gymnasium>=1.0"], "test": ["pytest", "gymnasium>=1.0", "stable-baselines3>=2.0"]},
        entry_points={"console_scripts": ["drl_nav = drl_nav.cli:main"]},
        ext_modules=[RAYCAST],
        cmdclass={"build_py": BuildPyWithData, "build_ext": BuildRaycastLibrary},
        zip_safe=False,
    )


if built_by_catkin():
    from catkin_pkg.python_setup import generate_distutils_setup

    setup(**generate_distutils_setup(packages=find_packages("src"), package_dir={"": "src"}))
else:
    setup(**pip_setup_arguments())
