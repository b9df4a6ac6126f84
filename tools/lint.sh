#!/bin/sh
# make lint: cppcheck and clang-tidy (configured in .clang-tidy) on firmware/ and hal/; the names,
# the opening line of every C file and the format (.clang-format).
# firmware/*/*.c is the portable core (its layer folders); the platform's and the boards' sources
# sit a level deeper (make check-portable holds both).
# Any finding fails. The boards are analysed for their own target (Cortex-M4F, newlib headers).
set -u
fail=0
out=$(mktemp)
run() { # what, command...
    what=$1; shift
    if "$@" > "$out" 2>&1; then echo "lint: $what: no findings"; else
        grep -v 'warnings generated' "$out"; echo "lint: $what: FINDINGS"; fail=1; fi
}
# ctuArrayIndex: cppcheck 2.10's whole-program pass takes the size of a 6-element array
# parameter (real_t y[RRR_NY]) from an unrelated 3-element declaration; checked by hand and by
# the sanitizers (make test SAN=1), so that one check is off.
run "cppcheck" cppcheck --enable=warning,style,performance,portability --std=c11 --inline-suppr -q \
    --suppress=ctuArrayIndex --error-exitcode=1 -Ifirmware -Ihal -DBOARD_DESC=board_stm32f405 \
    firmware/*/*.c firmware/platform/*/*.c firmware/boards/*/*.c sim_hal/regsim/*.c sim_hal/mcu/*.c sim_hal/mcu/*/*.c hal/*.h
run "clang-tidy (double)" clang-tidy --quiet firmware/*/*.c -- -std=c11 -Ifirmware -Ihal
run "clang-tidy (float)" clang-tidy --quiet firmware/*/*.c -- -std=c11 -Ifirmware -Ihal -DRRR_REAL_FLOAT
run "clang-tidy (platform, boards and QEMU images, Cortex-M4F)" clang-tidy --quiet firmware/platform/*/*.c \
    firmware/boards/*/*.c sim_hal/mcu/*.c -- -std=c11 \
    --target=armv7em-none-eabi -mcpu=cortex-m4 -mfloat-abi=hard -mfpu=fpv4-sp-d16 -DRRR_REAL_FLOAT \
    -D_DEFAULT_SOURCE -isystem /usr/lib/arm-none-eabi/include -Ifirmware -Ihal -Isim_hal -DBOARD_DESC=board_stm32f405
# RR(x) is Q12.19 in the fixed build: a literal beyond +-4096 does not fit (converting it is
# undefined; GCC saturates it silently). make prove found RR(1e6) in the overrun's fault value.
# A line marked "not fixed point" is another build's.
range_check() {
    awk '!/not fixed point/ {
             line = $0
             while (match(line, /RR\([-+]?[0-9][0-9.eE+-]*\)/)) {
                 v = substr(line, RSTART + 3, RLENGTH - 4) + 0
                 if (v >= 4096 || v <= -4096) {
                     print FILENAME ":" FNR ": " substr(line, RSTART, RLENGTH) " is beyond Q12.19"; bad = 1
                 }
                 line = substr(line, RSTART + RLENGTH)
             }
         }
         END { exit bad }' firmware/*/*.c firmware/*/*.h
}
run "RR() literals within Q12.19's range" range_check
# Names (docs/architecture.md, "Names"): every symbol the firmware's objects export begins with a
# prefix of the table; the portable core in double, float and fixed, the platform and the boards
# for their target. A new prefix goes into the table and the doc together.
CORE_PREFIXES='rrr_ rr_ hal_ link_'
PLATFORM_PREFIXES='board_ main Reset_Handler reset_c vector_table _init _fini'
names_check() {
    dir=$(mktemp -d); bad=0
    for real in "" -DRRR_REAL_FLOAT -DRRR_REAL_FIXED; do
        for c in firmware/*/*.c; do
            cc -std=c11 -c $real -Ifirmware -Ihal -o "$(obj "$dir" "$c")" "$c" || bad=1
        done
        (cd "$dir" && nm -A -g --defined-only $(find . -name '*.o')) | exported_outside "$CORE_PREFIXES" || bad=1
        find "$dir" -name '*.o' -exec rm -f {} +
    done
    for c in firmware/platform/*/*.c firmware/boards/*/*.c; do
        arm-none-eabi-gcc -std=c11 -c -mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 \
            -DRRR_REAL_FLOAT -Ifirmware -Ihal -DBOARD_DESC=board_stm32f405 \
            -o "$(obj "$dir" "$c")" "$c" || bad=1
    done
    (cd "$dir" && nm -A -g --defined-only $(find . -name '*.o')) | exported_outside "$CORE_PREFIXES $PLATFORM_PREFIXES" || bad=1
    rm -rf "$dir"
    return $bad
}
obj() { mkdir -p "$1/${2%/*}" && echo "$1/$2.o"; } # the object of source $2 under folder $1
exported_outside() { # prefixes (a word without "_" at its end is a whole name); stdin: nm -A
    awk -v prefixes="$1" 'BEGIN { n = split(prefixes, p, " ") }
        { name = $NF; ok = 0
          for (i = 1; i <= n; i++)
              if (substr(p[i], length(p[i])) == "_" ? index(name, p[i]) == 1 : name == p[i]) ok = 1
          if (name ~ /_(IRQ)?Handler$/) ok = 1  # the vector table'"'"'s (CMSIS names)
          if (!ok) { sub(/:.*/, "", $1); sub(/^\.\//, "", $1); sub(/\.o$/, "", $1); print $1 ": " name " is outside the table of prefixes"; bad = 1 } }
        END { exit bad }'
}
run "exported names within the table of prefixes" names_check
# The files of the folders given, with these suffixes, at any depth: git's list in a checkout,
# find's outside one (a copy of the tree). None is an error: a check must not pass on nothing.
files_of() { # "folder ..." suffix...
    dirs=$1; shift
    list=$(if git rev-parse --is-inside-work-tree > /dev/null 2>&1; then
        for d in $dirs; do for x in "$@"; do git ls-files -- "$d/*.$x"; done; done
    else
        for d in $dirs; do for x in "$@"; do find "$d" -type f -name "*.$x"; done; done
    fi | sort -u)
    [ -n "$list" ] || { echo "lint: no .$* file under $dirs" >&2; return 1; }
    echo "$list"
}
# Every C file opens with a line that says what it is: "/* name.c - what it does." (a program's
# may name the program, "rrr-sim - ...", on the line after a lone "/*"); "see name.h" is not it.
opening_check() {
    list=$(files_of 'firmware hal sim_hal sim apps host' c) || return 1
    bad=0
    for f in $list; do
        base=${f##*/}; prog=$(echo "${base%.c}" | tr _ -)
        first=$(sed -n 1p "$f"); second=$(sed -n 2p "$f")
        case "$first" in
        "/* $base - see "*) ;;
        "/* $base - "?*) continue ;;
        "/*") case "$second" in " * $base - "?* | " * $prog "*" - "?* | " * $prog - "?*) continue ;; esac ;;
        esac
        echo "$f:1: does not open with \"/* $base - what it is.\""; bad=1
    done
    return $bad
}
run "every C file opens with what it is" opening_check
# The format: .clang-format, pinned to clang-format-14 (another version formats otherwise).
# clang-format-14 -i FILE formats a file in place.
FORMATTED='firmware hal sim_hal sim host'
format_check() {
    list=$(files_of "$FORMATTED" c h) || return 1
    clang-format-14 --dry-run -Werror $list
}
run "the format (.clang-format) of $FORMATTED" format_check
rm -f "$out"
exit $fail
