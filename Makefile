# Developer entry points of drl_nav (GNU make). Every target is idempotent: a second run does nothing.
#
#   make setup   Debian ROS packages (only those missing), .venv with requirements.txt, and the catkin
#                workspace .catkin_ws/ whose devel space holds the generated drl_nav.msg / drl_nav.srv.
#   make test    setup + lint + the whole pytest suite inside the venv with the devel space sourced.
#   make test-fast  venv + the unit tests not marked `ros` or `slow` (no catkin build, no roscore).
#   make lint    ruff.
#   make demo    setup + `python -m drl_nav demo $(DEMO_ARGS)`.
#   make shell   an interactive shell with that same environment.
#   make clean   remove the catkin workspace and caches;  make distclean  also removes .venv.

SHELL := /bin/bash
# Not -u: the catkin and venv setup scripts read unset variables.
.SHELLFLAGS := -eo pipefail -c
.DEFAULT_GOAL := test

# Debian's ROS lives in the system interpreter; pyenv or conda shims earlier on PATH cannot see it.
SYSTEM_PYTHON := /usr/bin/python3
VENV := .venv
VENV_PYTHON := $(CURDIR)/$(VENV)/bin/python3
REQUIREMENTS_STAMP := $(VENV)/.requirements-installed
# Stock Noetic's Python: test/unit/test_python38.py runs the pure core there. The venv is made only where
# a 3.8 interpreter exists (pyenv's or python3.8 on PATH); without one, or if its pins cannot be installed,
# that test skips and `make test` goes on.
PYTHON38 := $(firstword $(wildcard $(HOME)/.pyenv/versions/3.8*/bin/python3.8) $(shell command -v python3.8 2>/dev/null))
VENV38 := .venv38
VENV38_STAMP := $(VENV38)/.requirements-installed

WS := .catkin_ws
# The workspace's package directory: one relative symlink per top-level entry of the repository.
# A single symlink to the repository root would put .catkin_ws inside its own package; rosrun's
# `find -L` would then walk the build and devel spaces and ask which copy of a node to run.
PKG_VIEW := $(WS)/src/drl_nav
# Named after the checkout's path, so that a moved checkout rebuilds.
CATKIN_STAMP := $(WS)/devel/.drl_nav-built-$(shell printf '%s' '$(CURDIR)' | cksum | cut -d' ' -f1)
CATKIN_INPUTS := package.xml CMakeLists.txt setup.py $(wildcard msg/*.msg srv/*.srv nodes/* src/drl_nav/sim/*.c)
# catkin_make runs with a bare environment: no shims, no other sourced workspace.
CATKIN_ENV := env -i HOME="$(HOME)" PATH=/usr/sbin:/usr/bin:/sbin:/bin LANG=C.UTF-8

# The venv first on PATH (so `#!/usr/bin/env python3` nodes see torch), then the devel space.
ROS_ENV := source $(VENV)/bin/activate && source $(WS)/devel/setup.bash

APT_PACKAGES := \
  catkin cmake g++ make python3-venv python3-yaml \
  ros-core rosbash rospack-tools \
  python3-rospy python3-rosbag python3-roslaunch python3-rostest python3-rosgraph python3-rospkg \
  python3-catkin-pkg ros-message-generation ros-message-runtime \
  ros-std-msgs libstd-msgs-dev ros-geometry-msgs libgeometry-msgs-dev \
  ros-sensor-msgs ros-nav-msgs ros-visualization-msgs ros-std-srvs \
  python3-std-msgs python3-sensor-msgs python3-nav-msgs python3-geometry-msgs \
  python3-visualization-msgs python3-std-srvs python3-rosgraph-msgs python3-tf2-ros python3-tf2-msgs \
  ros-rosgraph-msgs rviz xvfb imagemagick
SUDO := $(if $(filter 0,$(shell id -u)),,sudo)

.PHONY: setup apt venv venv38 catkin package-view test test-fast lint demo shell clean distclean

setup: apt venv catkin

apt:
	@if dpkg -s $(APT_PACKAGES) >/dev/null 2>&1; then \
	  echo "apt: all $(words $(APT_PACKAGES)) packages installed"; \
	else \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends $(APT_PACKAGES); \
	fi

venv: $(REQUIREMENTS_STAMP)

$(VENV)/bin/python3: | apt
	$(SYSTEM_PYTHON) -m venv --system-site-packages $(VENV)

$(REQUIREMENTS_STAMP): requirements.txt | $(VENV)/bin/python3
	$(VENV)/bin/python3 -m pip install -r requirements.txt
	touch $@

venv38:
	@if [ -z "$(PYTHON38)" ]; then echo "venv38: no Python 3.8 interpreter; test_python38 will skip"; \
	elif [ ! -f $(VENV38_STAMP) ] || [ requirements-py38-core.txt -nt $(VENV38_STAMP) ]; then \
	  ( $(PYTHON38) -m venv $(VENV38) && $(VENV38)/bin/python -m pip install -q -r requirements-py38-core.txt \
	    && touch $(VENV38_STAMP) ) || echo "venv38: could not install requirements-py38-core.txt; test_python38 will skip"; \
	fi

catkin: $(CATKIN_STAMP)

# Cheap and always run: picks up top-level entries added or removed since the last build.
package-view:
	@if [ -L $(PKG_VIEW) ]; then rm $(PKG_VIEW); fi
	@mkdir -p $(PKG_VIEW)
	@find $(PKG_VIEW) -maxdepth 1 -type l ! -exec test -e {} \; -delete
	@for entry in *; do \
	  if [ "$$(readlink $(PKG_VIEW)/$$entry)" != "../../../$$entry" ]; then \
	    ln -sfn ../../../$$entry $(PKG_VIEW)/$$entry; \
	  fi; \
	done

# PYTHON_EXECUTABLE is also the interpreter catkin writes into the devel-space node relays: the venv's,
# so nodes started by roslaunch or rosrun see torch whatever PATH says.
# CMake caches absolute paths: a workspace built at another path (a moved checkout) is built afresh.
$(CATKIN_STAMP): $(CATKIN_INPUTS) | package-view $(VENV)/bin/python3
	@if [ -f $(WS)/build/CMakeCache.txt ] && \
	    ! grep -qxF 'CMAKE_HOME_DIRECTORY:INTERNAL=$(CURDIR)/$(WS)/src' $(WS)/build/CMakeCache.txt; then \
	  echo "catkin: $(WS) was built at another path; building afresh"; rm -rf $(WS)/build $(WS)/devel; \
	fi
	cd $(WS) && $(CATKIN_ENV) catkin_make -DPYTHON_EXECUTABLE=$(VENV_PYTHON) -DCMAKE_BUILD_TYPE=Release
	touch $@

lint: venv
	$(VENV)/bin/ruff check .

# DRL_NAV_REQUIRE_ROS=1: tests marked `ros` fail, rather than skip, when the devel space is unusable.
test: setup lint venv38
	$(ROS_ENV) && $(if $(wildcard $(VENV38_STAMP)),DRL_NAV_PYTHON38=$(CURDIR)/$(VENV38)/bin/python) \
	  DRL_NAV_REQUIRE_ROS=1 python -m pytest test -q $(PYTEST_ARGS)

# The tier to run while editing: under 90 s on two cores. No devel space: drl_nav comes from src/, also for
# the CLI runs the tests start. PYTEST_ARGS: e.g. --durations=20, -x, -k NAME.
test-fast: venv
	PYTHONPATH=$(CURDIR)/src $(VENV)/bin/python3 -m pytest test/unit -q -m "not ros and not slow" $(PYTEST_ARGS)

demo: setup
	$(ROS_ENV) && python -m drl_nav demo $(DEMO_ARGS)

# --norc: a ~/.bashrc that initialises pyenv would put its python back in front of the venv's.
shell: setup
	$(ROS_ENV) && exec bash --norc -i

clean:
	rm -rf $(WS) .pytest_cache .ruff_cache
	find . -path ./$(VENV) -prune -o -name __pycache__ -type d -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV) $(VENV38)
