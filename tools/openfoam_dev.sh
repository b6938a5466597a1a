#!/usr/bin/env bash
# OpenFOAM v1912 headers and wmake for building pcddFoam against Debian's
# OpenFOAM libraries (which ship without either). Brings the source package
# of the installed libopenfoam, unpacks only src/, wmake/, etc/, bin/ and
# META-INFO/ into build/openfoam-dev, applies Debian's patches to them, builds
# wmake's tools and links the include trees (wmakeLnInclude) of the libraries
# the solver uses. Skips itself when the tree for the installed version is there.
set -euo pipefail

top=$(cd "$(dirname "$0")/.." && pwd)
dest="$top/build/openfoam-dev"
# Libraries whose headers pcddFoam (and its tests) include.
libs=(OpenFOAM OSspecific/POSIX finiteVolume meshTools)

say() { printf '[openfoam-dev] %s\n' "$*"; }
die() { printf '[openfoam-dev] error: %s\n' "$*" >&2; exit 1; }

src_version=$(dpkg-query -W -f='${source:Version}' libopenfoam 2>/dev/null) \
    || die "libopenfoam is not installed (make deps installs it)"
upstream=${src_version%-*}          # 1912.200626-1 -> 1912.200626
want_api=${upstream%%.*}            # 1912
want_patch=${upstream#*.}           # 200626

stamp="$dest/.ready"
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$src_version" ] \
   && [ -x "$dest/platforms/tools/linux64Gcc/wmkdepend" ]; then
    say "headers and wmake for OpenFOAM $src_version: present ($dest)"
    exit 0
fi

# A deb-src entry for the suite that holds openfoam, unless one exists.
if ! apt-cache showsrc openfoam 2>/dev/null | grep -qx "Version: $src_version"; then
    uri=$(apt-get indextargets --format '$(REPO_URI)' \
            'Codename: bookworm' 'Component: main' 'Created-By: Packages' | head -n1)
    [ -n "$uri" ] || die "no apt source for bookworm main found to derive a deb-src entry from"
    list=/etc/apt/sources.list.d/liggfoam-deb-src.sources
    say "adding deb-src entry for bookworm main ($list)"
    {
        echo "Types: deb-src"
        echo "URIs: $uri"
        echo "Suites: bookworm"
        echo "Components: main"
        [ -f /usr/share/keyrings/debian-archive-keyring.gpg ] \
            && echo "Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg"
    } > "$list"
    apt-get update -q
fi

pkgdir="$dest/package"
mkdir -p "$pkgdir"
orig="$pkgdir/openfoam_${upstream}.orig.tar.bz2"
if [ ! -f "$orig" ]; then
    say "fetching the source package openfoam=$src_version"
    (cd "$pkgdir" && apt-get source -q --download-only "openfoam=$src_version") \
        || die "apt-get source openfoam=$src_version failed (is a deb-src entry for bookworm main reachable?)"
fi
[ -f "$orig" ] || die "expected $orig from apt-get source, it is not there"

say "unpacking src/ wmake/ etc/ bin/ META-INFO/ of $(basename "$orig")"
tree="$dest/tree.new"
rm -rf "$tree" && mkdir -p "$tree"
root="openfoam-OpenFOAM-v${upstream}"   # the top folder of the upstream tarball
tar xjf "$orig" -C "$tree" --strip-components=1 \
    "$root/src" "$root/wmake" "$root/etc" "$root/bin" "$root/META-INFO"

# The unpacked source must be the version of the installed libraries.
api=$(sed -n 's/^api=//p' "$tree/META-INFO/api-info")
patchlevel=$(sed -n 's/^patch=//p' "$tree/META-INFO/api-info")
[ "$api" = "$want_api" ] && [ "$patchlevel" = "$want_patch" ] \
    || die "source is api=$api patch=$patchlevel but the installed libopenfoam is $src_version"

# Debian's own patches (hardening flags in wmake rules), as its build used them.
tar xJf "$pkgdir/openfoam_${src_version}.debian.tar.xz" -C "$pkgdir"
if [ -f "$pkgdir/debian/patches/series" ]; then
    while read -r p; do
        case "$p" in ''|'#'*) continue ;; esac
        patch -d "$tree" -p1 -s < "$pkgdir/debian/patches/$p" || die "Debian patch $p does not apply"
    done < "$pkgdir/debian/patches/series"
fi

# Swap the finished tree in only now, so a failed run leaves no half tree behind.
for d in src wmake etc bin META-INFO platforms; do rm -rf "${dest:?}/$d"; done
mv "$tree"/* "$dest"/ && rmdir "$tree"

# shellcheck source=/dev/null
. "$top/tools/openfoam_env.sh" build
say "building wmake's tools"
(cd "$WM_DIR/src" && ./Allmake >/dev/null)
for l in "${libs[@]}"; do
    wmakeLnInclude -u "$FOAM_SRC/$l" >/dev/null
done
echo "$src_version" > "$stamp"
say "ready: OpenFOAM $src_version headers and wmake in $dest"
