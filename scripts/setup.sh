#!/usr/bin/env bash
# Create .venv with Python >= 3.12 (py-pde 0.60 needs it) and install confgas with its test and fftw extras.
# With --oldest: create .venv-oldest instead and install the oldest versions pyproject.toml allows,
# pinned in constraints/oldest.txt (CI runs the test suite on both).
# Idempotent: re-running only reinstalls the project itself.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=.venv
pins=()
case "${1-}" in
    "") ;;
    --oldest) venv=.venv-oldest; pins=(-c constraints/oldest.txt) ;;
    *) echo "usage: bash scripts/setup.sh [--oldest]" >&2; exit 2 ;;
esac
works() { "$1" -c 'import sys; sys.exit(sys.version_info < (3, 12))' >/dev/null 2>&1; }
find_python() {
    # pyenv shims exist on PATH even for versions that are not selected: run each candidate.
    local root="${PYENV_ROOT:-$HOME/.pyenv}" cand
    for cand in python3.12 python3.13 python3 "$root"/versions/3.1[2-9]*/bin/python3; do
        works "$cand" && { command -v "$cand"; return; }
    done
    return 1
}
if [ ! -x "$venv/bin/python" ]; then
    py=$(find_python) || { echo "setup: no Python >= 3.12 found (tried PATH and pyenv)" >&2; exit 1; }
    echo "setup: creating $venv with $py"
    "$py" -m venv "$venv"
fi
if [ "$venv" = .venv ]; then
    # the optional FFTW transforms too (confgas.pde.transforms), so CI tests both backends (.venv-oldest: scipy);
    # where no pyfftw wheel installs, without them
    "$venv/bin/python" -m pip install -q -e ".[test,fftw]" \
        || { echo "setup: pyfftw not installable here; the PDE uses scipy's transforms" >&2
             "$venv/bin/python" -m pip install -q -e ".[test]"; }
else
    "$venv/bin/python" -m pip install -q "${pins[@]}" -e ".[test]"
fi
