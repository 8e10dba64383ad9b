#!/usr/bin/env bash
# Install into .venv if needed, then run the main job: a mission over DDS on the shipped building,
# the corridor ahead of a camera robot going dark, with co-adaptation and with adaptation off.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
cd "$root"
coadapt demo "$@"
