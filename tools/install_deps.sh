#!/usr/bin/env bash
# make deps: everything the toolkit needs on a fresh Debian 12 machine, as root.
# Idempotent: each step checks whether it is already done and skips itself,
# so a second run on a ready machine takes seconds.
set -euo pipefail

top=$(cd "$(dirname "$0")/.." && pwd)
python=${PYTHON:-python3}

say() { printf '[deps] %s\n' "$*"; }
die() { printf '[deps] error: %s\n' "$*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || die "run as root (apt-get installs the Debian packages)"
grep -q 'VERSION_CODENAME=bookworm' /etc/os-release \
    || die "this toolkit targets Debian 12 (bookworm); /etc/os-release says otherwise"

# 1. Debian packages --------------------------------------------------------
# liggghts/libliggghts-dev: the DEM code and its headers; openfoam/libopenfoam:
# the CFD code (binaries and libraries, no headers: see openfoam_dev.sh);
# flex: wmake's dependency scanner; dpkg-dev: apt-get source and
# dpkg-buildflags (used by Debian's wmake rules); python3-venv: the venv;
# libegl1, libegl-mesa0, libgl1-mesa-dri: VTK (pyvista) renders the
# report's pictures off-screen through EGL, without an X server;
# slurm-wlm, munge: batches on a Slurm cluster, and the one-node cluster of
# tools/slurm_local.sh that tries (and tests) them on this machine;
# paraview, python3-paraview: liggfoam view's ParaView and the pvbatch
# that tests its state (about 3 min more on a fresh machine); xvfb:
# Debian's ParaView renders through X only, so pictures without a display
# are made on a private Xvfb server.
packages=(liggghts libliggghts-dev openfoam libopenfoam
          openmpi-bin libopenmpi-dev g++ make cmake flex bzip2 xz-utils patch
          dpkg-dev python3-venv python3-dev libegl1 libegl-mesa0 libgl1-mesa-dri
          slurm-wlm munge paraview python3-paraview xvfb)
missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' \
        || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
    say "installing Debian packages: ${missing[*]}"
    apt-get update -q
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
else
    say "Debian packages: all ${#packages[@]} present"
fi

# 2. OpenFOAM headers and wmake ---------------------------------------------
bash "$top/tools/openfoam_dev.sh"

# 3. Python virtual environment with the liggfoam package -------------------
venv="$top/.venv"
stamp="$venv/.liggfoam-installed"
want=$(sha256sum "$top/pyproject.toml" | cut -d' ' -f1)
if [ -f "$stamp" ] && [ "$(cat "$stamp")" = "$want" ] && [ -x "$venv/bin/liggfoam" ]; then
    say "Python venv: up to date ($venv)"
else
    say "creating Python venv in $venv"
    [ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
    "$venv/bin/python" -m pip install -q --upgrade pip
    "$venv/bin/python" -m pip install -q -e "$top[test]"
    echo "$want" > "$stamp"
fi
say "ready"
