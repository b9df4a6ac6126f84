#!/bin/sh
# make check-portable: the firmware's layering, from its include lines.
# Usage: portable_check.sh LAYER... (firmware/'s layer folders, lowest first: the Makefile's FW_LAYERS)
#  - hal/ includes only itself; every layer folder includes only itself, the layers before it
#    and hal/; firmware/platform/<p>/ includes the layers, hal/ and firmware/platform/;
#    firmware/boards/<b>/ those and its own folder. Includes name their folder ("robot/model.h"),
#    seen from -Ifirmware -Ihal: no "../", and nothing resolves anywhere else (sim_hal/, apps/).
#  - nothing under firmware/ (the whole tree) includes an OS or host header, nor the plant;
#    the layers and hal/ name no board or chip.
#  - every source under firmware/ sits in a layer, platform or board folder, and every glob
#    matches something (a check that reads no file fails rather than passes).
set -u
[ $# -gt 0 ] || { echo "usage: $0 LAYER..." >&2; exit 2; }
# a failure is a line in $fails (files() runs in a subshell, where a variable would be lost)
fails=$(mktemp)
trap 'rm -f "$fails"' EXIT
bad() { echo "check-portable: $*" | tee -a "$fails" >&2; }
# the files of a glob, or a failure when it matches nothing
files() { # glob...
    found=
    for f in "$@"; do [ -e "$f" ] && found="$found $f"; done
    [ -n "$found" ] || bad "no file matches $*: the check would read nothing"
    echo "$found"
}
quoted() { sed -n 's/^[[:space:]]*#[[:space:]]*include[[:space:]]*"\([^"]*\)".*/\1/p' "$1"; }
# where an include may point, for a file: every allowed folder prefix (hal/ is "hal")
check_includes() { # file allowed-prefix...
    f=$1; shift
    for i in $(quoted "$f"); do
        case $i in */../*|../*) bad "$f includes $i: name the folder from firmware/, not a relative path"; continue ;; esac
        ok=0
        if [ -e "hal/$i" ]; then
            for a in "$@"; do [ "$a" = hal ] && ok=1; done
        elif [ -e "firmware/$i" ]; then
            d=${i%/*}
            [ "$d" != "$i" ] && for a in "$@"; do case $d in "$a"|"$a"/*) ok=1 ;; esac; done
        else
            bad "$f includes $i: not under firmware/ or hal/ (-Ifirmware -Ihal only)"; continue
        fi
        [ $ok = 1 ] || bad "$f includes $i: $(echo "$f" | cut -d/ -f1-2)/ may include only $*"
    done
}

# hal/: the contract, below everything
for f in $(files hal/*.h); do check_includes "$f" hal; done
# the layers, in order: each sees itself, those before it and hal/
below=hal
for l in "$@"; do
    [ -d "firmware/$l" ] || bad "firmware/$l: no such layer folder"
    below="$below $l"
    for f in $(files "firmware/$l"/*.c "firmware/$l"/*.h); do check_includes "$f" $below; done
done
layers=$below
# the platforms (the chip's port, shared by its boards), then the boards
for f in $(files firmware/platform/*/*.c firmware/platform/*/*.h); do check_includes "$f" $layers platform; done
for b in $(files firmware/boards/*/); do
    b=${b%/}
    for f in "$b"/*.c "$b"/*.h; do [ -e "$f" ] && check_includes "$f" $layers platform "${b#firmware/}"; done
done
# no source outside those folders (a flat firmware/x.c, or one in a folder not in the list)
for f in $(find firmware -name '*.[ch]' | sort); do
    case ${f#firmware/} in
        */*/*) case $f in firmware/platform/*/*|firmware/boards/*/*) continue ;; esac ;;
        */*) d=${f#firmware/}; d=${d%%/*}; case " $* " in *" $d "*) continue ;; esac ;;
    esac
    bad "$f: not in a layer folder ($*), firmware/platform/<p>/ or firmware/boards/<b>/"
done
# OS and host headers, the plant, anywhere under firmware/ and in hal/
os=$(grep -rnE '#[[:space:]]*include[[:space:]]*[<"](stdio|stdlib|malloc|pthread|unistd|time|sched|errno|signal|fcntl|lcm/lcm|sys/[a-z_]*|plant|sim_hal|regsim|scenario)\.h[>"]' \
    firmware hal --include='*.c' --include='*.h' || true)
[ -z "$os" ] || bad "an OS or host header, or the plant, under firmware/ or in hal/:
$os"
# the core and hal/ name no board or chip
core=$(for l in "$@"; do files "firmware/$l"/*.c "firmware/$l"/*.h; done)
# shellcheck disable=SC2086 # a list of files
chip=$(grep -nE 'stm32|STM32|netduino' $core $(files hal/*.h) || true)
[ -z "$chip" ] || bad "the portable core names a board or a chip:
$chip"
[ -s "$fails" ] && exit 1
echo "check-portable: hal/ < $(echo "$*" | sed 's/ / < /g') < platform/ < boards/: each folder includes only itself and those below it;"
echo "  firmware/ (the whole tree) and hal/ include no OS header and nothing of sim_hal/; the core names no board"
