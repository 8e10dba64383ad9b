#!/usr/bin/env bash
# Install into .venv if needed, then lint, type-check, look for dead code and run the whole test suite.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
cd "$root"
ruff check .
mypy
vulture
# Everything but the whole-stack missions on two workers; then the missions alone, one at a time
# (each is 16 processes on two cores). Exit 5 is "no test selected" (arguments naming only one kind).
status=0
pytest -n 2 -m "not whole_stack" "$@" || status=$?
[ "$status" -eq 0 ] || [ "$status" -eq 5 ] || exit "$status"
status=0
pytest -m whole_stack "$@" || status=$?
[ "$status" -eq 0 ] || [ "$status" -eq 5 ] || exit "$status"
