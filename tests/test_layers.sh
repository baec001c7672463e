#!/usr/bin/env bash
# The layer rule of host/ (host/check_layers.sh, docs/DESIGN.md section 2) on the tree as it is,
# and proof that the check catches what it should: a copy of host/ with one upward include, one
# include without its folder, and a loose file each make it fail (TAP).
set -u
root=${ROOT:-.}
echo "1..4"
out=$(bash "$root/host/check_layers.sh" "$root" 2>&1)
if [ $? -eq 0 ]; then
    echo "ok 1 - host/ keeps its layers"
else
    echo "not ok 1 - host/ breaks its layers"
    printf '%s\n' "$out" | grep -v '^ok' | sed 's/^/# /'
fi
work=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-layers.XXXXXX")
trap 'rm -rf "$work"' EXIT
# $1 = test number, $2 = description, $3 = the change to make in the copy (a shell snippet)
broken() {
    rm -rf "$work/t"; mkdir -p "$work/t"
    cp -r "$root/host" "$root/lib" "$work/t/"
    (cd "$work/t" && eval "$3")
    if bash "$work/t/host/check_layers.sh" "$work/t" >"$work/out" 2>&1; then
        echo "not ok $1 - $2 passes the check"
    elif grep -q "^not ok" "$work/out"; then
        echo "ok $1 - $2 fails the check"
    else
        echo "not ok $1 - $2: the check failed without naming a layer"
    fi
}
broken 2 "stats including analyze (upward)" \
    'printf "#include \"analyze/analysis.h\"\n" >>host/stats/chi2.h'
broken 3 "an include without its folder" \
    'printf "#include \"util.h\"\n" >>host/record/spool.c'
broken 4 "a loose source file in host/" 'printf "int x;\n" >host/loose.c'
