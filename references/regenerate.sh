#!/usr/bin/env bash
# Regenerates every golden file under references/golden/ from the independent
# reference scripts (see references/README.md).
#
# Makes two virtual environments if missing and installs their pinned requirements:
#   references/.venv-skfem    scikit-fem, Python 3.11 (PYTHON_SKFEM, default python3)
#   references/.venv-fenicsx  DOLFINx, Python 3.12 (PYTHON_FENICSX, default the
#                             pyenv 3.12.1 at ~/.pyenv/versions/3.12.1/bin/python3.12)
# then runs every scikit-fem script (skfem_*.py), every DOLFINx script
# (dolfinx_*.py), and compare_goldens.py, which asserts that the two codes agree and
# writes golden/agreement.json. Each script asserts its own checks and rewrites its
# golden file(s).
#
# The venvs (references/.venv-*) are local and untracked (.gitignore); never commit
# them. check_vtk_meshio.py checks pqcontact output and is not run here.
#
# usage: references/regenerate.sh          (from any directory)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
python_skfem="${PYTHON_SKFEM:-python3}"
python_fenicsx="${PYTHON_FENICSX:-$HOME/.pyenv/versions/3.12.1/bin/python3.12}"

# make_venv DIR PYTHON REQUIREMENTS
make_venv() {
    if [[ ! -x "$1/bin/python" ]]; then
        echo "creating $1 with $("$2" --version)"
        "$2" -m venv "$1"
    fi
    "$1/bin/python" -m pip install --quiet --disable-pip-version-check -r "$3"
}
make_venv "$here/.venv-skfem" "$python_skfem" "$here/requirements-skfem.txt"
make_venv "$here/.venv-fenicsx" "$python_fenicsx" "$here/requirements-fenicsx.txt"

mkdir -p "$here/golden"
cd "$here"
# run_all VENV GLOB
run_all() {
    local scripts=($2)
    if (( ${#scripts[@]} == 0 )) || [[ ! -e "${scripts[0]}" ]]; then
        echo "no reference scripts $2 in $here" >&2
        exit 1
    fi
    for script in "${scripts[@]}"; do
        echo "== $script"
        "$1/bin/python" "$script"
    done
}
run_all "$here/.venv-skfem" "skfem_*.py"
run_all "$here/.venv-fenicsx" "dolfinx_*.py"
echo "== compare_goldens.py"
"$here/.venv-skfem/bin/python" compare_goldens.py
