#!/usr/bin/env bash
# Makes the peers' virtual environments if missing and installs their pinned
# requirements (from PyPI):
#   references/.venv-skfem    scikit-fem and CHOLMOD (scikit-sparse, which builds against
#                             Debian's libsuitesparse-dev), Python 3.11 (PYTHON_SKFEM,
#                             default python3)
#   references/.venv-fenicsx  DOLFINx, Python 3.12 (PYTHON_FENICSX, default the pyenv
#                             3.12.1 at ~/.pyenv/versions/3.12.1/bin/python3.12)
# regenerate.sh calls it before it runs the reference scripts, .ci/run for the tests that
# need a peer (they skip with the reason when it is missing).
#
# usage: references/install-peers.sh [skfem] [fenicsx]   (default: both; any directory)
# Exits non-zero, naming what failed, if a venv could not be made; makes the others.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
python_skfem="${PYTHON_SKFEM:-python3}"
python_fenicsx="${PYTHON_FENICSX:-$HOME/.pyenv/versions/3.12.1/bin/python3.12}"

# make_venv DIR PYTHON REQUIREMENTS
make_venv() {
    if ! command -v "$2" >/dev/null; then
        echo "install-peers: no $2 for $1 (set PYTHON_SKFEM / PYTHON_FENICSX)" >&2
        return 1
    fi
    if [[ ! -x "$1/bin/python" ]]; then
        echo "creating $1 with $("$2" --version)"
        "$2" -m venv "$1" || return 1
    fi
    "$1/bin/python" -m pip install --quiet --disable-pip-version-check -r "$3"
}

tools=("$@")
(( ${#tools[@]} )) || tools=(skfem fenicsx)
failed=()
for tool in "${tools[@]}"; do
    case "$tool" in
        skfem)
            if ! pkg-config --exists cholmod 2>/dev/null && [[ ! -e /usr/include/suitesparse/cholmod.h ]]; then
                echo "install-peers: scikit-sparse needs CHOLMOD's headers: apt-get install -y libsuitesparse-dev" >&2
                failed+=(skfem)
                continue
            fi
            make_venv "$here/.venv-skfem" "$python_skfem" "$here/requirements-skfem.txt" || failed+=(skfem) ;;
        fenicsx)
            make_venv "$here/.venv-fenicsx" "$python_fenicsx" "$here/requirements-fenicsx.txt" || failed+=(fenicsx) ;;
        *)
            echo "install-peers: unknown tool '$tool' (skfem or fenicsx)" >&2
            exit 2 ;;
    esac
done
if (( ${#failed[@]} )); then
    echo "install-peers: not installed: ${failed[*]}" >&2
    exit 1
fi
