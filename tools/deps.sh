#!/bin/sh
# The Debian packages of the make targets, from the one list tools/debian-packages.txt.
#   deps.sh list [TARGET...]     the packages those targets need (every package when none)
#   deps.sh missing [TARGET...]  those of them that are not installed
#   deps.sh ensure TARGET...     install what is missing (apt-get, --no-install-recommends); when
#                                that cannot be done (offline, not root), say what is missing and
#                                how to get it, and fail
#   deps.sh targets              the target names the list uses
# RRR_OFFLINE=1: never reach for the network; anything missing is an error with its remedy.
set -u
here=$(dirname "$0")
LIST=${RRR_DEBIAN_LIST:-$here/debian-packages.txt}

packages() { # TARGET... -> package names, in list order
    awk -v want="$*" '
        BEGIN { n = split(want, w, " ") }
        /^[ \t]*(#|$)/ { next }
        { split($2, t, ","); hit = (n == 0)
          for (i in t) for (j = 1; j <= n; j++) if (t[i] == w[j]) hit = 1
          if (hit) print $1 }' "$LIST"
}

missing() {
    for p in $(packages "$@"); do
        dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || printf '%s ' "$p"
    done
}

check_targets() {
    known=$(awk '/^[ \t]*(#|$)/ { next } { n = split($2, t, ","); for (i = 1; i <= n; i++) print t[i] }' "$LIST" | sort -u)
    for t in "$@"; do
        echo "$known" | grep -qx "$t" || { echo "deps.sh: no target '$t' in $LIST (known: $(echo $known))" >&2; exit 2; }
    done
}

refuse() { # why, packages
    what=${RRR_TARGET:-$targets}
    cat >&2 <<EOF
make $what needs Debian packages that are not installed: $2
  $1
  install them with:  make deps     (once, with network: everything any target needs)
                  or: apt-get install --no-install-recommends $2
EOF
    exit 1
}

cmd=${1:-}
[ $# -gt 0 ] && shift
case $cmd in
    list) check_targets "$@"; packages "$@" ;;
    missing) check_targets "$@"; m=$(missing "$@"); [ -n "$m" ] && echo "$m"; exit 0 ;;
    targets) awk '/^[ \t]*(#|$)/ { next } { n = split($2, t, ","); for (i = 1; i <= n; i++) print t[i] }' "$LIST" | sort -u ;;
    ensure)
        [ $# -gt 0 ] || { echo "deps.sh ensure: name a target" >&2; exit 2; }
        check_targets "$@"
        targets="$*"
        m=$(missing "$@")
        [ -z "$m" ] && exit 0
        m=${m% }
        [ "${RRR_OFFLINE:-0}" = 1 ] && refuse "(RRR_OFFLINE=1: nothing is fetched)" "$m"
        SUDO=""
        if [ "$(id -u)" != 0 ]; then
            command -v sudo >/dev/null 2>&1 || refuse "(not root and no sudo: cannot install)" "$m"
            SUDO="sudo -n"
        fi
        log=$(mktemp "${TMPDIR:-/tmp}/rrr-apt.XXXXXX")
        echo "installing Debian packages for make $targets: $m"
        # apt-get update fails at once without a network (no retries, short timeouts)
        if ! $SUDO apt-get update -q -o Acquire::Retries=0 -o Acquire::http::Timeout=20 > "$log" 2>&1 ||
           grep -qE '^(W|E): (Failed to fetch|Some index files failed)' "$log"; then
            reason=$(grep -E '^(W|E):' "$log" | head -1)
            rm -f "$log"
            refuse "(the package index cannot be fetched, offline? apt-get said: ${reason:-nothing})" "$m"
        fi
        # shellcheck disable=SC2086
        if ! DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends \
                -o Acquire::Retries=0 $m > "$log" 2>&1; then
            reason=$(grep -E '^E:' "$log" | head -1)
            rm -f "$log"
            refuse "(apt-get install failed: ${reason:-see apt-get's output})" "$m"
        fi
        grep -E '^(Need to get|After this operation)' "$log" | sed 's/^/  /'
        rm -f "$log"
        m=$(missing "$@")
        [ -z "$m" ] || refuse "(still not installed after apt-get)" "$m"
        ;;
    *) echo "usage: deps.sh list|missing|ensure|targets [TARGET...]" >&2; exit 2 ;;
esac
