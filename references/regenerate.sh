#!/usr/bin/env bash
# Regenerates every golden file under references/golden/ from the independent
# reference scripts (see references/README.md).
#
# Makes the two virtual environments if missing and installs their pinned requirements
# (install-peers.sh: references/.venv-skfem with scikit-fem, references/.venv-fenicsx
# with DOLFINx), then runs every scikit-fem script (skfem_*.py), every DOLFINx script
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
"$here/install-peers.sh"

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
