# Environment for OpenFOAM v1912 from Debian's packages. Source it:
#   . tools/openfoam_env.sh build   wmake against build/openfoam-dev (make build)
#   . tools/openfoam_env.sh run     run solvers and utilities (what the scripts set)
# The values are those of Debian's own build of the package (debian/rules).
_lf_top=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
export WM_PROJECT=OpenFOAM WM_PROJECT_VERSION=v1912
export WM_ARCH=linux64 WM_COMPILER=Gcc WM_COMPILER_TYPE=system WM_COMPILER_LIB_ARCH=64
export WM_PRECISION_OPTION=DP WM_LABEL_SIZE=32 WM_LABEL_OPTION=Int32
export WM_COMPILE_OPTION=Opt WM_OPTIONS=linux64GccDPInt32Opt WM_MPLIB=SYSTEMOPENMPI
export FOAM_MPI=openmpi-system MPI_ARCH_PATH=/usr/lib/x86_64-linux-gnu/openmpi
if [ "${1:-run}" = build ]; then
    export WM_PROJECT_DIR="$_lf_top/build/openfoam-dev"
    export WM_DIR="$WM_PROJECT_DIR/wmake"
    export FOAM_SRC="$WM_PROJECT_DIR/src" FOAM_ETC="$WM_PROJECT_DIR/etc"
    # Built executables and libraries go to the project's build tree.
    export FOAM_APPBIN="$_lf_top/build/bin" FOAM_USER_APPBIN="$_lf_top/build/bin"
    export FOAM_LIBBIN=/usr/lib FOAM_USER_LIBBIN="$_lf_top/build/lib"
    export PATH="$WM_DIR:$PATH"
else
    export WM_PROJECT_DIR=/usr/share/openfoam
fi
unset _lf_top
