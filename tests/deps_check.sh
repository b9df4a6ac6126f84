#!/bin/sh
# make test-deps: the dependency lists are the only way anything gets installed.
#  1. nothing but tools/deps.sh runs apt-get or dpkg -i, and nothing but tools/venv.sh reaches
#     PyPI (a pip install elsewhere must be --no-index, from the wheelhouse);
#  2. every `$(ENSURE) TARGET` in the Makefile names a target of tools/debian-packages.txt, and
#     every target the list names is a make target;
#  3. every package the list names is one Debian knows (when apt's lists are there);
#  4. make deps installs every target's packages.
# (CI adds the dynamic check: make test runs offline after make deps.)
set -u
cd "$(dirname "$0")/.."
fail=0
bad() { echo "deps-check: $*"; fail=1; }

files=$(git ls-files 'Makefile' '*.sh' '*.py' '*.mk' '.ci/*' 2>/dev/null) ||
    files=$(find Makefile .ci tools tests apps -path tools/rrr_tools/rrr -prune -o \( -name Makefile -o -name '*.sh' \
            -o -name '*.py' -o -name '*.mk' -o -path '.ci/*' \) -type f -print)
for f in $files; do
    case $f in tools/deps.sh|tools/venv.sh|tests/deps_check.sh) continue ;; esac
    hits=$(grep -nE 'apt-get +(install|update)|apt +install|dpkg +-i|pip(3)? +(install|download)|-m +pip +(install|download)' "$f" |
           grep -v -- '--no-index' || true)
    [ -n "$hits" ] && bad "$f installs outside tools/deps.sh / tools/venv.sh:" && echo "$hits"
done

known=$(sh tools/deps.sh targets)
ensured=$(sed -n 's/^[[:space:]]*\$(ENSURE)[[:space:]]*//p' Makefile mk/*.mk | tr ' ' '\n' | sort -u)
for t in $ensured; do
    echo "$known" | grep -qx "$t" || bad "the Makefile ensures '$t', which tools/debian-packages.txt does not name"
done
for t in $known; do
    [ "$t" = build ] && continue
    cat Makefile mk/*.mk | grep -qE "^$t:" || bad "tools/debian-packages.txt names target '$t', which the Makefile does not have"
    echo "$ensured" | grep -qx "$t" || bad "target '$t' is in the list but the Makefile never checks it"
done

# 4. make deps (deps-apt) installs every target's packages: make test runs make coverage and
#    the rest offline afterwards (a fresh machine once failed there: gcovr was left out)
all=$(sed -n '/^deps-apt:/,/^$/s/^[[:space:]]*\$(ENSURE)[[:space:]]*//p' Makefile | tr ' ' '\n')
for t in $known; do
    echo "$all" | grep -qx "$t" || bad "make deps (deps-apt) does not install target '$t''s packages"
done

if [ -n "$(apt-cache policy 2>/dev/null | grep -m1 http)" ]; then
    for p in $(sh tools/deps.sh list); do
        apt-cache show "$p" > /dev/null 2>&1 || bad "Debian has no package '$p' (tools/debian-packages.txt)"
    done
else
    echo "deps-check: apt has no package lists here: package names not checked"
fi
n=$(sh tools/deps.sh list | wc -l)
[ $fail = 0 ] && echo "deps-check: $n Debian packages, $(echo "$known" | wc -l) targets; nothing installs outside the lists"
exit $fail
