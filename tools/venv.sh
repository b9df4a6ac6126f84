#!/bin/sh
# The Python side of the dependencies: a wheelhouse (every wheel the tools, their tests and the
# bench need, downloaded once by `make deps`) and the .venv installed from it with --no-index,
# so that only `make deps` ever reaches PyPI.
#   venv.sh fetch     create .venv if needed and download into the wheelhouse (network)
#   venv.sh install   (re)install .venv from the wheelhouse, offline; if the wheelhouse lacks
#                     something and RRR_OFFLINE is not 1, fetch first
#   venv.sh check     install only when .venv is missing or older than the requirements
# Environment: PYTHON (python3), VENV (.venv), WHEELHOUSE (.wheelhouse).
set -eu
PY=${PYTHON:-python3}
VENV=${VENV:-.venv}
WH=${WHEELHOUSE:-.wheelhouse}
VPY=$VENV/bin/python
REQS="tools/requirements.txt tools/bench/requirements.txt tools/requirements-oldest.txt"
PIP="-m pip --disable-pip-version-check -q"

mkvenv() {
    [ -x "$VPY" ] && return 0
    "$PY" -m venv "$VENV" || { echo "venv.sh: '$PY -m venv' failed: on Debian install python3-venv (make deps)" >&2; exit 1; }
}

fetch() {
    mkvenv
    mkdir -p "$WH"
    echo "downloading the Python wheels into $WH"
    # each requirements file resolves on its own (the oldest tested set pins other versions)
    for r in $REQS; do
        "$VPY" $PIP download --retries 1 --timeout 30 -d "$WH" -r "$r" || {
            echo "venv.sh: cannot download the wheels of $r (no network?). Run 'make deps' on a machine with network." >&2
            exit 1; }
    done
}

install_offline() {
    "$VPY" $PIP install --no-index --find-links "$WH" -r tools/requirements.txt -r tools/bench/requirements.txt &&
    "$VPY" $PIP install --no-index --find-links "$WH" --no-deps -e tools
}

install() {
    mkvenv
    if ! install_offline 2> "$VENV/pip-error.txt"; then
        if [ "${RRR_OFFLINE:-0}" = 1 ]; then
            echo "venv.sh: the wheelhouse $WH lacks what $VENV needs ($(tail -n 1 "$VENV/pip-error.txt"))." >&2
            echo "  RRR_OFFLINE=1: nothing is fetched. Run 'make deps' once with network." >&2
            exit 1
        fi
        fetch
        install_offline || { echo "venv.sh: installing $VENV from $WH failed" >&2; exit 1; }
    fi
    rm -f "$VENV/pip-error.txt"
    touch "$VENV/.stamp"
}

case ${1:-} in
    fetch) fetch ;;
    install) install ;;
    check)
        ok=1
        [ -x "$VPY" ] && [ -f "$VENV/.stamp" ] || ok=0
        for f in $REQS tools/pyproject.toml; do [ $ok = 1 ] && [ "$VENV/.stamp" -nt "$f" ] || ok=0; done
        [ $ok = 1 ] || install ;;
    *) echo "usage: venv.sh fetch|install|check" >&2; exit 2 ;;
esac
