#!/bin/sh
# install-test.sh - installs uvtrace into a temporary DESTDIR, compiles and
# runs a program against it with pkg-config (static and shared), uninstalls,
# and checks that nothing is left. Prints "install: N passed, N failed".
# With OpenImageIO, also: the module is installed beside the library, the
# installed command and both programs read a PNG through it, and neither
# libuvtrace nor the command needs OpenImageIO or libstdc++ at link time.
# Then: the float library installed beside the double one (its own name,
# .pc and command; a program built against each), what each library
# exports (tests/symbols-test.sh), when `make install` runs ldconfig, and
# the README's "A first program" run literally with HOME in a temporary
# folder, right after the install above with another prefix.
set -u
make=${MAKE:-make}
# A library built with the sanitizers (make test SAN=1) cannot be loaded by
# the plain programs this test builds ("ASan runtime does not come first"),
# and nobody installs one: the install is tested in the normal build.
if [ "${SAN:-0}" = 1 ]; then
    echo "SKIP the install test under SAN=1: a sanitized libuvtrace.so cannot load into plain programs (make test-install)"
    echo "install: 0 passed, 0 failed"
    exit 0
fi
tmp=$(mktemp -d "${TMPDIR:-/tmp}/uvt-install.XXXXXX") || exit 1
top=$(cd "$(dirname "$0")/.." && pwd)
trap 'rm -rf "$tmp"' EXIT
passed=0
failed=0
ok() { passed=$((passed + 1)); }
bad() { failed=$((failed + 1)); echo "install-test: FAILED: $1"; }

prefix=/opt/uvtrace-test
if $make --no-print-directory -s install REAL=double DESTDIR="$tmp/root" PREFIX=$prefix >"$tmp/log" 2>&1; then ok; else cat "$tmp/log"; bad "make install"; fi
if $make --no-print-directory -s install REAL=float DESTDIR="$tmp/root" PREFIX=$prefix >"$tmp/log" 2>&1; then ok; else cat "$tmp/log"; bad "make install REAL=float"; fi
pcdir="$tmp/root$prefix/lib/pkgconfig"
[ -f "$pcdir/uvtrace.pc" ] && ok || bad "uvtrace.pc installed"
[ -f "$tmp/root$prefix/include/uvtrace.h" ] && ok || bad "uvtrace.h installed"
[ -x "$tmp/root$prefix/bin/uvtrace" ] && ok || bad "uvtrace installed"

cat > "$tmp/prog.c" <<'EOC'
#include <stdio.h>
#include <string.h>
#include <uvtrace.h>
int main(int argc, char **argv)
{
    uvt_sphere s = { { 0, 0, 0 }, 1 };
    uvt_vec2 uv = uvt_sphere_uv(s, uvt_v3(1, 0, 0));
    if (argc > 1) { /* read an image: "W x H x C" or the error */
        uvt_image img;
        uvt_diag d;
        char msg[1024];
        memset(&d, 0, sizeof d);
        if (uvt_image_load(argv[1], 0, &img, &d) != UVT_OK) {
            printf("%s\n", uvt_diag_format(&d, msg, sizeof msg));
            return 1;
        }
        printf("%d x %d x %d\n", img.width, img.height, img.channels);
        uvt_image_free(&img);
        return 0;
    }
    printf("%s %.2f %.2f\n", uvt_version(), (double)uv.x, (double)uv.y);
    return strcmp(uvt_version(), UVT_VERSION_STRING) != 0 || uvt_real_size() != (int)sizeof(uvt_real);
}
EOC
if ! command -v pkg-config >/dev/null 2>&1; then
    # Without pkg-config the .pc file cannot be exercised: check only that
    # install and uninstall put everything in place and take it away again.
    echo "SKIP building against the installed library: pkg-config is not installed (make deps)"
    for r in double float; do
        if $make --no-print-directory -s uninstall REAL=$r DESTDIR="$tmp/root" PREFIX=$prefix >"$tmp/log" 2>&1; then ok; else cat "$tmp/log"; bad "make uninstall REAL=$r"; fi
    done
    left=$(find "$tmp/root" -type f -o -type l | head -n 5)
    [ -z "$left" ] && ok || bad "files left after uninstall: $left"
    echo "install: $passed passed, $failed failed"
    [ $failed -eq 0 ]
    exit
fi
# pkg-config with a sysroot-less DESTDIR: rewrite the prefix on the fly.
export PKG_CONFIG_PATH="$pcdir"
pcn() { name=$1; shift; pkg-config --define-variable=prefix="$tmp/root$prefix" \
       --define-variable=libdir="$tmp/root$prefix/lib" \
       --define-variable=includedir="$tmp/root$prefix/include" "$@" "$name"; }
pc() { pcn uvtrace "$@"; }
cflags=$(pc --cflags)
if cc -std=c99 $cflags "$tmp/prog.c" -o "$tmp/prog_static" "$tmp/root$prefix/lib/libuvtrace.a" $(pc --libs --static | sed 's/-luvtrace//') >"$tmp/log" 2>&1 \
   && "$tmp/prog_static" > "$tmp/out"; then ok; else cat "$tmp/log"; bad "static link through pkg-config"; fi
if cc -std=c99 $cflags "$tmp/prog.c" -o "$tmp/prog_shared" $(pc --libs) >"$tmp/log" 2>&1 \
   && LD_LIBRARY_PATH="$tmp/root$prefix/lib" "$tmp/prog_shared" > "$tmp/out2"; then ok; else cat "$tmp/log"; bad "shared link through pkg-config"; fi
grep -q ' 0.50 0.50$' "$tmp/out" 2>/dev/null && ok || bad "installed program's output ($(cat "$tmp/out" 2>/dev/null))"

# No link-time OpenImageIO or C++ runtime, whatever the build.
lib="$tmp/root$prefix/lib"
bin="$tmp/root$prefix/bin/uvtrace"
needs=$(readelf -d "$lib/libuvtrace.so" "$bin" 2>/dev/null | grep NEEDED | grep -Ei 'OpenImageIO|stdc\+\+')
if command -v readelf >/dev/null 2>&1; then
    [ -z "$needs" ] && ok || bad "libuvtrace.so or uvtrace needs at link time: $needs"
fi
# The static library: no C++ symbol (mangled _Z..., __cxa_...) left undefined.
if command -v nm >/dev/null 2>&1; then
    cxx=$(nm -u "$lib/libuvtrace.a" 2>/dev/null | grep -E ' (_Z|__cxa_|__gxx_)' | head -n 3)
    [ -z "$cxx" ] && ok || bad "libuvtrace.a needs C++ symbols: $cxx"
fi
if grep -v '^#' "$pcdir/uvtrace.pc" | grep -Eq 'OpenImageIO|stdc\+\+'; then
    bad "uvtrace.pc names OpenImageIO or libstdc++"
else
    ok
fi
if "$bin" --version | grep -q OpenImageIO; then
    # The module beside the library; the installed command, a program
    # linked with the shared library and one linked statically (installed
    # into bin/, as a program would be) read a PNG through it.
    mod=$(ls "$lib" | grep '^libuvtrace-oiio\.so\.' | head -n 1)
    [ -n "$mod" ] && ok || bad "the OpenImageIO module is installed in $lib"
    top=$(cd "$(dirname "$0")/.." && pwd)
    if "$bin" warp "$top/textures/ppm/checker_8x8.ppm" "$tmp/c.png" --affine 1 0 0 0 1 0 >"$tmp/log" 2>&1 &&
        "$bin" warp "$tmp/c.png" "$tmp/c.ppm" --affine 1 0 0 0 1 0 >>"$tmp/log" 2>&1; then ok; else cat "$tmp/log"; bad "installed uvtrace writes and reads a PNG"; fi
    out=$(LD_LIBRARY_PATH="$lib" "$tmp/prog_shared" "$tmp/c.png" 2>&1)
    [ "$out" = "8 x 8 x 3" ] && ok || bad "shared-linked program reads a PNG: $out"
    cp "$tmp/prog_static" "$tmp/root$prefix/bin/prog_static"
    out=$("$tmp/root$prefix/bin/prog_static" "$tmp/c.png" 2>&1)
    [ "$out" = "8 x 8 x 3" ] && ok || bad "static-linked program reads a PNG: $out"
    rm -f "$tmp/root$prefix/bin/prog_static"
    out=$(UVT_OIIO_MODULE="$tmp/none.so" LD_LIBRARY_PATH="$lib" "$tmp/prog_shared" "$tmp/c.png" 2>&1)
    case $out in *"PNG files need OpenImageIO"*"make deps"*) ok ;; *) bad "module missing: $out" ;; esac
fi

# The float library beside the double one: its own files, and a program
# built through uvtrace-float.pc runs with uvt_real = float (prog.c checks
# uvt_real_size() against its own sizeof(uvt_real)), while the double one
# still does.
for f in lib/libuvtrace-float.so.0 lib/libuvtrace-float.a lib/pkgconfig/uvtrace-float.pc bin/uvtrace-float; do
    [ -e "$tmp/root$prefix/$f" ] && ok || bad "$f installed beside the double library"
done
grep -q 'UVT_REAL_FLOAT=1' "$pcdir/uvtrace-float.pc" && ! grep -q 'UVT_REAL_FLOAT' "$pcdir/uvtrace.pc" && ok || bad "only uvtrace-float.pc defines UVT_REAL_FLOAT"
if cc -std=c99 $(pcn uvtrace-float --cflags) "$tmp/prog.c" -o "$tmp/prog_float" $(pcn uvtrace-float --libs) >"$tmp/log" 2>&1 \
   && LD_LIBRARY_PATH="$lib" "$tmp/prog_float" > "$tmp/out3" && LD_LIBRARY_PATH="$lib" "$tmp/prog_shared" > "$tmp/out2"; then ok; else cat "$tmp/log" "$tmp/out3"; bad "programs against uvtrace-float.pc and uvtrace.pc, side by side"; fi
needs=$(readelf -d "$tmp/prog_float" 2>/dev/null | grep NEEDED | grep -o 'libuvtrace[^]]*')
[ "$needs" = "libuvtrace-float.so.0" ] && ok || bad "the float program needs $needs, not libuvtrace-float.so.0"
"$tmp/root$prefix/bin/uvtrace-float" --version 2>&1 | grep -q float && ok || bad "uvtrace-float --version names float: $("$tmp/root$prefix/bin/uvtrace-float" --version 2>&1)"

# What the installed libraries and the module export (tests/symbols-test.sh).
mod=$(ls "$lib" | grep '^libuvtrace-oiio\.so\.' | head -n 1)
if "$top/tests/symbols-test.sh" "$tmp/root$prefix/include" "$lib/libuvtrace.so" ${mod:+"$lib/$mod"} > "$tmp/sym" 2>&1; then ok; else cat "$tmp/sym"; bad "exported symbols of libuvtrace.so"; fi
grep '^SKIP' "$tmp/sym"
if "$top/tests/symbols-test.sh" "$tmp/root$prefix/include" "$lib/libuvtrace-float.so" "" -DUVT_REAL_FLOAT=1 > "$tmp/sym" 2>&1; then ok; else cat "$tmp/sym"; bad "exported symbols of libuvtrace-float.so"; fi

# Uninstalling the float library leaves the double one whole (the headers
# and the module are shared); then nothing is left.
if $make --no-print-directory -s uninstall REAL=float DESTDIR="$tmp/root" PREFIX=$prefix >"$tmp/log" 2>&1; then ok; else cat "$tmp/log"; bad "make uninstall REAL=float"; fi
if cc -std=c99 $cflags "$tmp/prog.c" -o "$tmp/prog_shared" $(pc --libs) >"$tmp/log" 2>&1 \
   && LD_LIBRARY_PATH="$lib" "$tmp/prog_shared" > "$tmp/out2"; then ok; else cat "$tmp/log"; bad "the double library still builds after uninstalling the float one"; fi
[ ! -e "$lib/libuvtrace-float.so" ] && [ ! -e "$tmp/root$prefix/bin/uvtrace-float" ] && ok || bad "uninstall REAL=float left its files"
if $make --no-print-directory -s uninstall REAL=double DESTDIR="$tmp/root" PREFIX=$prefix >"$tmp/log" 2>&1; then ok; else cat "$tmp/log"; bad "make uninstall"; fi
left=$(find "$tmp/root" -type f -o -type l | head -n 5)
[ -z "$left" ] && ok || bad "files left after uninstall: $left"

# ldconfig: run by an install as root, without DESTDIR, into a folder the
# dynamic linker searches; not into DESTDIR or a home folder.
if [ "$(id -u)" -eq 0 ] && grep -qsx /usr/local/lib /etc/ld.so.conf /etc/ld.so.conf.d/*.conf; then
    $make --no-print-directory -s -n install REAL=double PREFIX=/usr/local > "$tmp/n1" 2>&1
    grep -qx 'ldconfig' "$tmp/n1" && ok || bad "make install PREFIX=/usr/local as root does not run ldconfig"
else
    echo "SKIP the ldconfig check for /usr/local: not root, or /usr/local/lib is not in /etc/ld.so.conf*"
fi
$make --no-print-directory -s -n install REAL=double PREFIX=/usr/local DESTDIR="$tmp/d" > "$tmp/n2" 2>&1
$make --no-print-directory -s -n install REAL=double PREFIX="$tmp/home/.local" > "$tmp/n3" 2>&1
! grep -qx 'ldconfig' "$tmp/n2" "$tmp/n3" && ok || bad "make install runs ldconfig with DESTDIR or into a home folder"

# The README's "A first program", its home-folder route run as written
# (HOME is a temporary folder; `make` runs in the source tree), right after
# the installs above wrote .pc files for another prefix.
mkdir -p "$tmp/home" "$tmp/first"
awk '/^## A first program/ { on = 1; next } on && /^## / { exit }
     on && /^```c$/ { c = 1; next } c && /^```$/ { c = 0; exit } c' "$top/README.md" > "$tmp/first/first.c"
awk '/^## A first program/ { on = 1; next } on && /^## / { exit }
     on && /^```sh$/ { b = 1; t = ""; next } b && /^```$/ { b = 0; if (t ~ /HOME\/\.local/) { printf "%s", t; exit } next }
     b { t = t $0 "\n" }' "$top/README.md" > "$tmp/first/block.sh"
grep -q 'PREFIX=\$HOME/.local' "$tmp/first/block.sh" && grep -q 'int main' "$tmp/first/first.c" && ok || bad "the README's first program and its \$HOME/.local commands"
{
    echo "make() { command $make -C '$top' --no-print-directory -s REAL=double \"\$@\"; }"
    echo "set -e"
    cat "$tmp/first/block.sh"
} > "$tmp/first/run.sh"
(cd "$tmp/first" && HOME="$tmp/home" PKG_CONFIG_PATH= sh "$tmp/first/run.sh") > "$tmp/first/out" 2>&1
rc=$?
grep '^# ' "$tmp/first/block.sh" | sed 's/^# //' > "$tmp/first/expected"
grep -Fx -f "$tmp/first/expected" "$tmp/first/out" > "$tmp/first/got"
if [ $rc -eq 0 ] && [ -s "$tmp/first/expected" ] && cmp -s "$tmp/first/expected" "$tmp/first/got"; then ok; else
    cat "$tmp/first/run.sh" "$tmp/first/out"; bad "the README's first program, shared and static, against PREFIX=\$HOME/.local"; fi
needs=$(readelf -d "$tmp/first/first_static" 2>/dev/null | grep NEEDED | grep libuvtrace)
[ -x "$tmp/first/first_static" ] && [ -z "$needs" ] && ok || bad "first_static is static in libuvtrace: $needs"

echo "install: $passed passed, $failed failed"
[ $failed -eq 0 ]
