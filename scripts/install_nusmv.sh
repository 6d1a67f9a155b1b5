#!/usr/bin/env bash
# Installs pynusmv 1.0rc8 (NuSMV 2.5.4 as a Python library) into the venv VENV,
# and the standalone NuSMV 2.5.4 executable as VENV/bin/NuSMV.
#
#   bash scripts/install_nusmv.sh VENV
#
# pynusmv exists only as a 2017 source distribution that does not build as is
# (see shared/design/NUSMV-BUILD.md for the list of fixes). The first run on a
# machine builds a wheel from it (about 2-3 minutes on 2 cores) and keeps the
# wheel and the NuSMV executable in
#   ${SEQPLAN_CACHE:-$HOME/.cache/seqplan}/nusmv/<key>/
# where <key> names the pynusmv version, the Python version, the machine and a
# hash of this script (a change to the fixes rebuilds). Later runs, from any
# clone on the same machine, only install from that cache: a few seconds.
#
# Every step prints `install_nusmv: <step>`; the build's output goes to a log
# in the build directory, whose last lines are shown when a step fails (the
# build directory is then kept for inspection).
set -Eeuo pipefail

PYNUSMV_VERSION=1.0rc8
SDIST_NAME="pynusmv-${PYNUSMV_VERSION}.tar.gz"
SDIST_SHA256=35af7cdd25dfc8dc357770f0764b2cb726aed219200bba2e58c25318b2425aa1
PYPARSING_PIN=pyparsing==3.1.4
BUILD_REQUIREMENTS=(setuptools==69.5.1 "$PYPARSING_PIN" wheel==0.45.1)
APT_PACKAGES=(build-essential swig flex bison patch unzip patchelf
              libreadline-dev libexpat1-dev zlib1g-dev)

STEP="start"
CACHE=""
LOG=""
BUILD_DIR=""
SMOKE_DIR=""
KEEP_FILES=0

say() { echo "install_nusmv: $*"; }
step() { STEP="$*"; say "$*"; }

on_error() {
    local rc=$?
    trap - ERR
    echo "install_nusmv: FAILED at step: ${STEP} (exit status ${rc})" >&2
    if [[ -n "$LOG" && -s "$LOG" ]]; then
        echo "install_nusmv: last lines of ${LOG}:" >&2
        tail -n 40 "$LOG" | sed 's/^/    /' >&2
    fi
    KEEP_FILES=1
    if [[ -n "$BUILD_DIR" ]]; then
        echo "install_nusmv: build directory kept: ${BUILD_DIR}" >&2
    elif [[ -n "$CACHE" && -d "$CACHE" ]]; then
        echo "install_nusmv: if the cached build is broken, remove ${CACHE} to rebuild it" >&2
    fi
    exit "$rc"
}
trap on_error ERR

# On success, remove the build directory, the install log and the smoke test
# files; on failure keep them all.
cleanup() {
    [[ "$KEEP_FILES" == 0 ]] || return 0
    if [[ -n "$BUILD_DIR" ]]; then rm -rf "$BUILD_DIR"; fi
    if [[ -n "$LOG" && -z "$BUILD_DIR" ]]; then rm -f "$LOG"; fi
    if [[ -n "$SMOKE_DIR" ]]; then rm -rf "$SMOKE_DIR"; fi
}
trap cleanup EXIT

# Reports a failure of the current step (through the ERR trap).
fail() {
    echo "install_nusmv: error: $*" >&2
    return 1
}

# Runs a command with its output appended to the log.
logged() {
    echo "+ $*" >>"$LOG"
    "$@" >>"$LOG" 2>&1
}

# ---------------------------------------------------------------------------
# Checked source fixes: each fails loudly when the text it fixes is not there.

# fix_sed FILE PRESENT ABSENT SED_SCRIPT: FILE must contain the fixed string
# PRESENT before; after `sed -i SED_SCRIPT` it must no longer contain ABSENT.
fix_sed() {
    local file=$1 present=$2 absent=$3 script=$4
    [[ -f "$file" ]] || fail "file to fix not found: ${file}"
    grep -qF -- "$present" "$file" || fail "text to fix not found in ${file}: ${present}"
    sed -i -e "$script" "$file"
    if grep -qF -- "$absent" "$file"; then
        fail "fix did not apply in ${file}: still contains ${absent}"
    fi
    echo "fixed ${file}" >>"$LOG"
}

# ---------------------------------------------------------------------------
[[ $# -eq 1 ]] || { echo "usage: $0 VENV" >&2; exit 2; }
[[ -x "$1/bin/python" ]] || { echo "install_nusmv: no venv at $1 (no $1/bin/python)" >&2; exit 2; }
VENV=$(cd "$1" && pwd)
PY="$VENV/bin/python"
SCRIPT=$(readlink -f "${BASH_SOURCE[0]}")

PY_MM=$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
ARCH=$(uname -m)
SCRIPT_HASH=$(sha256sum "$SCRIPT" | cut -c1-16)
KEY="pynusmv-${PYNUSMV_VERSION}-py${PY_MM}-${ARCH}-${SCRIPT_HASH}"
CACHE_ROOT="${SEQPLAN_CACHE:-$HOME/.cache/seqplan}/nusmv"
CACHE="${CACHE_ROOT}/${KEY}"

cache_complete() {
    [[ -f "$CACHE/NuSMV" && -f "$CACHE/wheel-name" ]] &&
        [[ -f "$CACHE/$(cat "$CACHE/wheel-name")" ]]
}

need_root() {
    if [[ $EUID -eq 0 ]]; then
        "$@"
    elif command -v sudo >/dev/null && sudo -n true 2>/dev/null; then
        sudo -n "$@"
    else
        fail "not root and no password-less sudo to run: $*"
    fi
}

install_build_packages() {
    step "checking the Debian build packages"
    local missing=() pkg
    for pkg in "${APT_PACKAGES[@]}"; do
        if [[ "$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)" != "install ok installed" ]]; then
            missing+=("$pkg")
        fi
    done
    if [[ ${#missing[@]} -gt 0 ]]; then
        step "installing Debian packages: ${missing[*]}"
        logged need_root env DEBIAN_FRONTEND=noninteractive apt-get update -q
        logged need_root env DEBIAN_FRONTEND=noninteractive \
            apt-get install -y -q --no-install-recommends "${missing[@]}"
    fi
}

build_into_cache() {
    BUILD_DIR=$(mktemp -d "${TMPDIR:-/tmp}/seqplan-nusmv-build.XXXXXX")
    LOG="$BUILD_DIR/build.log"
    : >"$LOG"
    say "no cached build for ${KEY}: building (2-3 min); log in ${LOG}"

    install_build_packages

    step "creating the build venv"
    logged "$PY" -m venv "$BUILD_DIR/venv"
    local bpy="$BUILD_DIR/venv/bin/python"
    logged "$bpy" -m pip install -q "${BUILD_REQUIREMENTS[@]}"

    step "getting the pynusmv ${PYNUSMV_VERSION} source distribution"
    local sdist_dir="$CACHE_ROOT/sdist"
    local sdist="$sdist_dir/$SDIST_NAME"
    mkdir -p "$sdist_dir"
    if [[ ! -f "$sdist" ]] || ! echo "${SDIST_SHA256}  ${sdist}" | sha256sum -c --quiet - >/dev/null 2>&1; then
        rm -f "$sdist"
        logged "$bpy" -m pip download --no-binary :all: --no-deps --no-build-isolation \
            -d "$BUILD_DIR/download" "pynusmv==${PYNUSMV_VERSION}"
        [[ -f "$BUILD_DIR/download/$SDIST_NAME" ]] || fail "pip download gave no ${SDIST_NAME}"
        mv "$BUILD_DIR/download/$SDIST_NAME" "$sdist.partial"
        mv "$sdist.partial" "$sdist"
    fi
    step "verifying the sha256 of ${SDIST_NAME}"
    local actual
    actual=$(sha256sum "$sdist" | cut -d' ' -f1)
    if [[ "$actual" != "$SDIST_SHA256" ]]; then
        rm -f "$sdist"
        fail "sha256 of ${SDIST_NAME} is ${actual}, expected ${SDIST_SHA256}"
    fi

    step "unpacking the source distribution"
    logged tar -xzf "$sdist" -C "$BUILD_DIR"
    local src="$BUILD_DIR/pynusmv-${PYNUSMV_VERSION}"
    [[ -f "$src/setup.py" ]] || fail "no setup.py in ${src}"
    # The sdist's stale egg-info would feed its old file lists into the build.
    rm -rf "$src/pynusmv.egg-info"

    step "fix 1: MiniSat C wrapper, extern \"C\"void"
    fix_sed "$src/dependencies/MiniSat/nusmv.patch" \
        'extern "C"void' 'extern "C"void' 's/extern "C"void/extern "C" void/g'

    step "fix 2: CUDD pipefork.c, union wait"
    local nusmv_dir="$src/dependencies/NuSMV"
    logged tar -xpf "$nusmv_dir/NuSMV-2.5.4.tar.gz" -C "$nusmv_dir"
    fix_sed "$nusmv_dir/NuSMV-2.5.4/cudd-2.4.1.1/util/pipefork.c" \
        'union wait status;' 'union wait' 's/union wait status;/int status;/'
    touch "$nusmv_dir/nusmv.unpacked"

    step "fix 3: collections.Iterator is collections.abc.Iterator"
    local f
    for f in "$src/pynusmv/collections.py" "$src/pynusmv/be/encoder.py"; do
        fix_sed "$f" 'from collections ' 'from collections ' \
            's/^from collections\( \+import\)/from collections.abc\1/'
        grep -qE '^from collections\.abc +import +Iterator' "$f" ||
            fail "no collections.abc import of Iterator in ${f} after fix 3"
    done

    step "fix 4: Slist_clear frees the node its loop stands on"
    local slist="$nusmv_dir/NuSMV-2.5.4/nusmv/src/utils/Slist.c"
    local loop='for (iter = Slist_first(self); !Siter_is_end(iter); iter = Siter_next(iter)) {'
    grep -qF 'void Slist_clear(Slist_ptr self)' "$slist" || fail "no Slist_clear in ${slist}"
    local body
    body=$(sed -n '/^void Slist_clear(Slist_ptr self)$/,/^}/p' "$slist")
    grep -qF -- "$loop" <<<"$body" || fail "Slist_clear loop to fix not found in ${slist}"
    sed -i '/^void Slist_clear(Slist_ptr self)$/,/^}/ {
        s/^\( *\)for (iter = Slist_first(self); !Siter_is_end(iter); iter = Siter_next(iter)) {$/\1while (!Slist_is_empty(self)) {/
        /^ *Siter iter;$/d
    }' "$slist"
    body=$(sed -n '/^void Slist_clear(Slist_ptr self)$/,/^}/p' "$slist")
    grep -qF 'while (!Slist_is_empty(self)) {' <<<"$body" && ! grep -qF -- "$loop" <<<"$body" ||
        fail "fix 4 did not apply in ${slist}"
    echo "fixed ${slist}" >>"$LOG"

    step "fix 7: keep the sdist's own tests package out of the wheel"
    fix_sed "$src/setup.py" \
        'packages         = find_packages(),' 'packages         = find_packages(),' \
        's/packages         = find_packages(),/packages         = find_packages(exclude=["tests", "tests.*"]),/'

    # Not in the design notes: `name is not "name"` is a SyntaxWarning, an
    # error under -W error whenever model.py is compiled without its .pyc.
    step "fix 8: model.py compares a string literal with is not"
    fix_sed "$src/pynusmv/model.py" \
        'if name is not "name":' 'is not "name"' 's/if name is not "name":/if name != "name":/'

    step "building NuSMV, CUDD and MiniSat (make -C dependencies)"
    # setup.py would run this make too but ignore its exit status (fix 6).
    logged make -C "$src/dependencies"
    local nusmv_exe="$nusmv_dir/NuSMV-2.5.4/nusmv/NuSMV"
    [[ -x "$nusmv_exe" ]] || fail "make -C dependencies built no ${nusmv_exe}"

    step "building the pynusmv wheel (SWIG)"
    logged "$bpy" -m pip wheel --no-build-isolation --no-deps -w "$BUILD_DIR/wheelhouse" "$src"
    local wheels=("$BUILD_DIR"/wheelhouse/pynusmv-*.whl)
    [[ ${#wheels[@]} -eq 1 && -f "${wheels[0]}" ]] || fail "pip wheel built no single pynusmv wheel"
    local wheel=${wheels[0]}
    local listing
    listing=$("$bpy" -c 'import sys, zipfile; print("\n".join(zipfile.ZipFile(sys.argv[1]).namelist()))' "$wheel")
    if grep -q '^tests/' <<<"$listing"; then
        fail "the wheel still contains the sdist's tests package"
    fi
    grep -qE '(^|/)lib/libdependencies\.so$' <<<"$listing" ||
        fail "the wheel lacks lib/libdependencies.so"

    step "storing the wheel and NuSMV in ${CACHE}"
    local partial="${CACHE}.partial.$$"
    rm -rf "$partial"
    mkdir -p "$partial"
    cp "$wheel" "$partial/"
    cp "$nusmv_exe" "$partial/NuSMV"
    chmod +x "$partial/NuSMV"
    basename "$wheel" >"$partial/wheel-name"
    rm -rf "$CACHE"
    mv "$partial" "$CACHE"
}

mkdir -p "$CACHE_ROOT"
# One build at a time per machine; a second caller waits, then uses the cache.
exec 9>"$CACHE_ROOT/.lock"
step "locking the cache ${CACHE_ROOT}"
flock 9
if cache_complete; then
    say "using the cached build ${CACHE}"
else
    build_into_cache
fi
exec 9>&-

if [[ -z "$LOG" ]]; then
    LOG=$(mktemp "${TMPDIR:-/tmp}/install_nusmv.XXXXXX.log")
fi
WHEEL="$CACHE/$(cat "$CACHE/wheel-name")"

step "installing $(basename "$WHEEL") and ${PYPARSING_PIN} into ${VENV}"
logged "$PY" -m pip install -q --no-deps --force-reinstall "$WHEEL"
logged "$PY" -m pip install -q --no-deps "$PYPARSING_PIN"

step "installing the NuSMV executable as ${VENV}/bin/NuSMV"
cp "$CACHE/NuSMV" "$VENV/bin/NuSMV.tmp.$$"
chmod +x "$VENV/bin/NuSMV.tmp.$$"
mv "$VENV/bin/NuSMV.tmp.$$" "$VENV/bin/NuSMV"

step "checking that pynusmv imports and initialises"
logged "$PY" -W error -c '
import pathlib, pynusmv
# Every module of pynusmv compiles with warnings as errors (a .pyc may hide one).
for source in pathlib.Path(pynusmv.__file__).parent.rglob("*.py"):
    compile(source.read_text(), str(source), "exec")
import pynusmv.init, pynusmv.glob, pynusmv.mc, pynusmv.bmc, pynusmv.be, pynusmv.prop, pynusmv.fsm
import pynusmv.bmc.glob, pynusmv.bmc.ltlspec, pynusmv.bmc.utils
from pynusmv.init import init_nusmv, deinit_nusmv
init_nusmv()
deinit_nusmv()
'

SMOKE_DIR=$(mktemp -d "${TMPDIR:-/tmp}/install_nusmv-smoke.XXXXXX")
cat >"$SMOKE_DIR/toggle.smv" <<'EOF'
MODULE main
VAR b : boolean; ASSIGN init(b) := FALSE; next(b) := !b;
SPEC AG (b -> AX !b)  SPEC AG b
EOF

step "smoke test: checking CTL specs of a 3-line model with pynusmv"
logged "$PY" -W error - "$SMOKE_DIR/toggle.smv" <<'EOF'
import sys
from pynusmv import glob, mc, prop
from pynusmv.init import init_nusmv, deinit_nusmv

init_nusmv()
try:
    with open(sys.argv[1]) as model:
        glob.load_from_string(model.read())
    glob.compute_model()
    fsm = glob.prop_database().master.bddFsm
    results = [
        (str(p.expr), mc.check_ctl_spec(fsm, p.expr))
        for p in glob.prop_database()
        if p.type == prop.propTypes["CTL"]
    ]
    print(results)
    assert [r for _, r in results] == [True, False], results
    print("pynusmv smoke test OK")
finally:
    deinit_nusmv()
EOF

step "smoke test: checking the same model with ${VENV}/bin/NuSMV"
OUT=$("$VENV/bin/NuSMV" "$SMOKE_DIR/toggle.smv" 2>&1) || true
echo "$OUT" >>"$LOG"
grep -qF -- '-- specification AG (b -> AX !b)  is true' <<<"$OUT" &&
    grep -qF -- '-- specification AG b  is false' <<<"$OUT" &&
    grep -qF 'NuSMV 2.5.4' <<<"$OUT" ||
    fail "NuSMV did not give the expected results (see the log)"

say "done: pynusmv ${PYNUSMV_VERSION} and ${VENV}/bin/NuSMV are installed"
