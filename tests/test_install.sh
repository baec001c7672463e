#!/usr/bin/env bash
# make install into a staging directory: every file in place, and a program built against the
# installed headers and library through the installed pkg-config file computes a variance.
#
# test_install.sh fresh (a suite of make test-full: it builds everything from nothing, about a
# minute): copies the working tree as git sees it (tracked and untracked files that are not
# ignored, so uncommitted changes count; no build/) into a temporary directory, runs
# `make install PREFIX=/opt/a DESTDIR=...` there with no build directory at all, checks that the
# tool, the library, the headers and the .pc file are installed and that the tool runs, then
# installs again from the same tree with PREFIX=/opt/b and checks that this .pc file names /opt/b.
# (Two bugs of the past: the install rule named the tool before host.mk defined it, so a fresh
# clone failed; and the .pc file was a build product, so a second install kept the first PREFIX.)
set -u
if [ "${1:-}" = fresh ]; then
    fresh=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-fresh.XXXXXX")
    trap 'rm -rf "$fresh"' EXIT
    cd "$ROOT" || exit 1
    if ! git rev-parse --is-inside-work-tree >/dev/null 2>&1; then
        echo "1..1"
        echo "ok 1 # SKIP $ROOT is not a git working tree: no file list to copy"
        exit 0
    fi
    echo "1..5"
    mkdir -p "$fresh/src"
    # files deleted in the working tree are still listed by --cached: copy only what exists
    git ls-files -z --cached --others --exclude-standard |
        while IFS= read -r -d '' f; do [ -e "$f" ] && printf '%s\0' "$f"; done |
        tar -cf - --null -T - | tar -C "$fresh/src" -xf -
    if [ -f "$fresh/src/Makefile" ] && [ ! -e "$fresh/src/build" ]; then
        echo "ok 1 - the working tree copied ($(cd "$fresh/src" && find . -type f | wc -l) files, no build directory)"
    else
        echo "not ok 1 - copy of the working tree"
    fi
    # a make of its own: not the jobserver of the make test that runs this suite
    fresh_make() {
        env -u MAKEFLAGS -u MFLAGS -u MAKELEVEL make -C "$fresh/src" --no-print-directory -j2 \
            CFLAGS="-O0" install "$@"
    }
    if fresh_make PREFIX=/opt/a DESTDIR="$fresh/a" >"$fresh/a.log" 2>&1; then
        echo "ok 2 - make install PREFIX=/opt/a DESTDIR=... from nothing"
    else
        echo "not ok 2 - make install PREFIX=/opt/a from a fresh copy"; tail -n 30 "$fresh/a.log" | sed 's/^/# /'
    fi
    missing=""
    for f in bin/tg8a lib/libtg8a.a lib/pkgconfig/tg8a.pc include/tg8a/tg8a_octave.h \
             include/tg8a/tg8a_opts.h; do
        [ -f "$fresh/a/opt/a/$f" ] || missing="$missing $f"
    done
    if [ -z "$missing" ] && "$fresh/a/opt/a/bin/tg8a" sim --list-params >/dev/null 2>&1; then
        echo "ok 3 - tool, library, headers and .pc installed under /opt/a; the tool runs"
    else
        echo "not ok 3 - missing:${missing:- none} (or the installed tool does not run)"
    fi
    pc_prefix() { sed -n 's/^prefix=//p' "$1" 2>/dev/null; }
    if [ "$(pc_prefix "$fresh/a/opt/a/lib/pkgconfig/tg8a.pc")" = /opt/a ]; then
        echo "ok 4 - the .pc file names prefix=/opt/a"
    else
        echo "not ok 4 - .pc prefix '$(pc_prefix "$fresh/a/opt/a/lib/pkgconfig/tg8a.pc")', want /opt/a"
    fi
    fresh_make PREFIX=/opt/b DESTDIR="$fresh/b" >"$fresh/b.log" 2>&1
    pc="$fresh/b/opt/b/lib/pkgconfig/tg8a.pc"
    if [ "$(pc_prefix "$pc")" = /opt/b ] && grep -q '^libdir=/opt/b/lib$' "$pc" &&
       ! grep -q /opt/a "$pc" && [ -x "$fresh/b/opt/b/bin/tg8a" ]; then
        echo "ok 5 - a second install from the same tree with PREFIX=/opt/b: its .pc names /opt/b"
    else
        echo "not ok 5 - second install with PREFIX=/opt/b (.pc prefix '$(pc_prefix "$pc")')"
        sed 's/^/# /' "$pc" 2>/dev/null; tail -n 20 "$fresh/b.log" | sed 's/^/# /'
    fi
    exit 0
fi
echo "1..3"
stage=$(mktemp -d "${TMPDIR:-/tmp}/tg8a-install.XXXXXX")
trap 'rm -rf "$stage"' EXIT
cd "$ROOT" || exit 1
if make --no-print-directory -s install PREFIX=/opt/tg8a DESTDIR="$stage" BUILD="$BUILD_DIR" >"$stage/log" 2>&1; then
    echo "ok 1 - make install PREFIX DESTDIR"
else
    echo "not ok 1 - make install PREFIX DESTDIR"; sed 's/^/# /' "$stage/log"
fi
missing=""
for f in include/tg8a/tg8a_octave.h include/tg8a/tg8a_opts.h include/tg8a/tg8a_selftest.h \
         lib/libtg8a.a lib/pkgconfig/tg8a.pc bin/tg8a; do
    [ -f "$stage/opt/tg8a/$f" ] || missing="$missing $f"
done
if [ -z "$missing" ] && [ -x "$stage/opt/tg8a/bin/tg8a" ]; then
    echo "ok 2 - headers, library, pkg-config file and tool installed"
else
    echo "not ok 2 - missing:$missing"
fi
cat >"$stage/probe.c" <<'C'
#include <stdio.h>
#include "tg8a_octave.h"
int main(void)
{
    tg8a_oct_t s;
    tg8a_oct_point_t p;
    const int32_t x[4] = {1, 3, 2, 6};
    if (tg8a_oct_init(&s, NULL) != TG8A_OK || tg8a_oct_add_block(&s, x, 4) != TG8A_OK ||
        tg8a_oct_get(&s, 0, TG8A_EST_AVAR, &p) != TG8A_OK) {
        return 1;
    }
    printf("%.17g %u\n", p.var, p.n_terms); /* differences 2, -1, 4: 21 / 6 */
    return 0;
}
C
# the .pc file names the final prefix; point pkg-config at the staged copy with a sysroot
flags=$(PKG_CONFIG_PATH="$stage/opt/tg8a/lib/pkgconfig" PKG_CONFIG_SYSROOT_DIR="$stage" \
        pkg-config --cflags --libs tg8a 2>&1)
if cc -std=c99 "$stage/probe.c" $flags -o "$stage/probe" 2>"$stage/cc.log" &&
   [ "$("$stage/probe")" = "3.5 3" ]; then
    echo "ok 3 - a program built with pkg-config --cflags --libs tg8a works"
else
    echo "not ok 3 - probe build or result (flags: $flags)"; sed 's/^/# /' "$stage/cc.log"
fi
