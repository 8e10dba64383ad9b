#!/usr/bin/env bash
# Make .venv hold CoAdapt and everything it needs; reinstall only when pyproject.toml changed.
# Sourced by scripts/demo.sh and scripts/test.sh. Needs Python 3.11+ (Debian 12, Ubuntu 24.04).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
venv="${COADAPT_VENV:-$root/.venv}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"

python="${PYTHON:-python3}"
if ! "$python" -c 'import sys; sys.exit(sys.version_info < (3, 11))' 2>/dev/null; then
    echo "CoAdapt needs Python 3.11 or newer as '$python' (set PYTHON=... to choose another)" >&2
    exit 2
fi
if ! "$python" -c 'import ensurepip, venv' 2>/dev/null; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
    else
        echo "Python's venv module is missing: install it (Debian/Ubuntu: sudo apt-get install python3-venv)" >&2
        exit 2
    fi
fi
# the ROS interface package is built with cmake and a C++ compiler against the Python headers
headers="$("$python" -c 'import sysconfig; print(sysconfig.get_paths()["include"])')/Python.h"
if ! command -v cmake >/dev/null || ! command -v g++ >/dev/null || [ ! -f "$headers" ]; then
    if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null; then
        apt-get update -qq && apt-get install -y -qq cmake g++ python3-dev >/dev/null
    else
        echo "building the ROS interfaces needs cmake, g++ and the Python headers" \
             "(Debian/Ubuntu: sudo apt-get install cmake g++ python3-dev)" >&2
        exit 2
    fi
fi
stamp="$venv/.coadapt-installed"
if [ ! -f "$stamp" ] || [ "$root/pyproject.toml" -nt "$stamp" ]; then
    echo "installing CoAdapt into $venv ..." >&2
    "$python" -m venv "$venv"
    "$venv/bin/python" -m pip install -q --disable-pip-version-check --upgrade pip
    "$venv/bin/python" -m pip install -q --disable-pip-version-check -e "$root[dev]"
    touch "$stamp"
fi
# ROS 2 Jazzy wheels and msgs_schema/coadapt_msgs (its own stamp: a no-op when unchanged)
COADAPT_VENV="$venv" bash "$root/scripts/install_ros.sh"
# An editable install leaves our modules uncompiled, and where PYTHONDONTWRITEBYTECODE is set
# every `coadapt` process compiles them again (~50 ms of a cold plan): compile them once here
# (quick when nothing changed; a stale file is recompiled in memory, never misread).
"$venv/bin/python" -m compileall -q -j 0 "$root"/world_description "$root"/adaptation_manager \
    "$root"/robot_sim "$root"/probes "$root"/evaluation "$root"/coadapt "$root"/config >/dev/null
export PATH="$venv/bin:$PATH"
