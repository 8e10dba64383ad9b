#!/usr/bin/env bash
# Install into .venv if needed, then lint, type-check, look for dead code and run the whole test suite.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
cd "$root"
ruff check .
mypy
vulture
pytest -n 2 --dist loadgroup "$@"
