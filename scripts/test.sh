#!/usr/bin/env bash
# Install into .venv if needed, then lint, type-check, look for dead code and run the whole test suite.
set -euo pipefail
source "$(dirname "${BASH_SOURCE[0]}")/bootstrap.sh"
cd "$root"
ruff check .
mypy
vulture
# The unit tests on two workers; then the DDS integration tests one at a time (each starts real
# processes that need the two cores: in parallel they time one another out); the whole-stack
# missions (16 processes each) last. Exit 5 is "no test selected".
run() {
    local status=0
    pytest "$@" || status=$?
    [ "$status" -eq 0 ] || [ "$status" -eq 5 ] || exit "$status"
}
if [ "$#" -gt 0 ]; then  # what the arguments select, as pytest takes them
    run "$@"
    exit 0
fi
run -n 2 -m "not whole_stack" --ignore=tests/integration
run -m "not whole_stack" tests/integration
run -m whole_stack
