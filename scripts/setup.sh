#!/usr/bin/env bash
# Create .venv with Python >= 3.12 (py-pde 0.60 needs it) and install confgas with its test extra.
# Idempotent: re-running only reinstalls the project itself.
set -euo pipefail
cd "$(dirname "$0")/.."
find_python() {
    for cand in python3.13 python3.12; do
        command -v "$cand" >/dev/null 2>&1 && { command -v "$cand"; return; }
    done
    local root="${PYENV_ROOT:-$HOME/.pyenv}"
    for cand in "$root"/versions/3.1[2-9]*/bin/python3; do
        [ -x "$cand" ] && { echo "$cand"; return; }
    done
    return 1
}
if [ ! -x .venv/bin/python ]; then
    py=$(find_python) || { echo "setup: no Python >= 3.12 found (tried PATH and pyenv)" >&2; exit 1; }
    echo "setup: creating .venv with $py"
    "$py" -m venv .venv
fi
.venv/bin/python -m pip install -q -e ".[test]"
