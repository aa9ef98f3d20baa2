#!/usr/bin/env bash
# The dlltool rustc runs for a `raw-dylib` import (`-C dlltool=`, set by xtask/src/cross.rs for
# the win64 build): MinGW-w64's x86_64-w64-mingw32-dlltool, run so that no absolute path reaches
# the import library, and from it the DLL.
#
# rustc writes the import library of each raw-dylib DLL (std's bcryptprimitives.dll, ...) into a
# temporary folder of its own (`<target>/.../deps/rustcXXXXXX/`) and hands dlltool that path as
# `-l`. dlltool names the import library's head and tail symbols after the `-l` argument
# (`_head_` + the path with every character that is not a letter or digit turned into `_`), and
# GNU ld keeps those symbols in the DLL's COFF symbol table: the DLL then held the target
# folder's path and a random name, and differed between any two builds. Here dlltool runs in
# the output's own folder with bare file names, so the symbols are `_head_<lib>_dll_imports_lib`
# wherever and whenever the build runs. Every other argument is passed on unchanged.
set -euo pipefail

real="${EHRA_REAL_DLLTOOL:-x86_64-w64-mingw32-dlltool}"
args=()
out=""
while [ $# -gt 0 ]; do
    case "$1" in
        -l|--output-lib)
            out="$2"
            args+=("$1" "$(basename "$2")")
            shift 2
            ;;
        --temp-prefix)
            args+=("$1" "$(basename "$2")")
            shift 2
            ;;
        -d|--input-def)
            # An absolute path: dlltool only reads it (its name reaches no symbol).
            args+=("$1" "$(cd "$(dirname "$2")" && pwd)/$(basename "$2")")
            shift 2
            ;;
        *)
            args+=("$1")
            shift
            ;;
    esac
done
if [ -z "$out" ]; then
    echo "dlltool-deterministic.sh: no -l OUTPUT among the arguments; refusing to guess" >&2
    exit 2
fi
cd "$(dirname "$out")"
exec "$real" "${args[@]}"
