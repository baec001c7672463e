#!/usr/bin/env bash
# The layer rule of host/ (docs/DESIGN.md section 2), as a TAP suite: a file in host/<layer>/
# includes only headers of its own folder, of the layers below it, or of lib/, and names the
# folder of every host header ("record/stream.h"). One test per layer.
# Usage: check_layers.sh [ROOT]
set -u
root=${1:-${ROOT:-.}}
cd "$root" || exit 2

# layer: the folders it may include besides its own (the lower layers it uses).
declare -A below=(
    [base]=""
    [io]="base"
    [record]="base io"
    [sim]="base record"
    [stats]="base record"
    [analyze]="base record stats"
    [selftest]="base record stats"
    [db]="base record stats selftest"
    [report]="base record stats analyze selftest"
    [cli]="base io record sim stats analyze selftest db report"
)
order="base io record sim stats analyze selftest db report cli"

# every folder of host/ with sources must be a known layer
n=0 fail=0
echo "1..$(( $(echo $order | wc -w) + 1 ))"
unknown=""
for d in host/*/; do
    d=${d%/}; d=${d#host/}
    [ -n "${below[$d]+x}" ] || unknown="$unknown $d"
done
n=$((n + 1))
if [ -z "$unknown" ] && [ -z "$(ls host/*.c host/*.h 2>/dev/null)" ]; then
    echo "ok $n - every source of host/ is in a layer folder"
else
    echo "not ok $n - folders without a layer:${unknown:- none}; loose files: $(ls host/*.[ch] 2>/dev/null | tr '\n' ' ')"
    fail=1
fi
# every quoted include of host/, as "file:header" lines, read by one awk (one process for the
# whole tree instead of one per file)
declare -A incs=()
while IFS= read -r line; do
    f=${line%%:*}
    incs[$f]+="${line#*:} "
done < <(awk '/^[ \t]*#[ \t]*include[ \t]*"/ {
                  s = $0; sub(/^[^"]*"/, "", s); sub(/".*$/, "", s); print FILENAME ":" s }' \
             host/*/*.[ch])
for layer in $order; do
    n=$((n + 1))
    bad=""
    for f in host/"$layer"/*.[ch]; do
        [ -e "$f" ] || continue
        for inc in ${incs[$f]:-}; do
            case "$inc" in
            */*)
                dir=${inc%%/*}
                ok=0
                [ "$dir" = "$layer" ] && ok=1
                for b in ${below[$layer]}; do [ "$dir" = "$b" ] && ok=1; done
                [ -f "host/$inc" ] || ok=0
                [ $ok -eq 1 ] || bad="$bad $f:$inc"
                ;;
            *)
                [ -f "lib/$inc" ] || bad="$bad $f:$inc"
                ;;
            esac
        done
    done
    if [ -z "$bad" ]; then
        echo "ok $n - $layer includes only ${below[$layer]:-nothing} below it and lib/"
    else
        echo "not ok $n - $layer breaks the layer rule:"
        for b in $bad; do echo "#   $b"; done
        fail=1
    fi
done
exit $fail
