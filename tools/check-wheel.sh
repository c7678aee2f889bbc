#!/bin/sh
# Packaging as a user meets it (called by .ci/run after `make test`): build the sdist and, from
# it, the wheel (python -m build), with no deprecation warning; check that the wheel carries the
# package data (WGSL, web/, py.typed); install it into a fresh virtual environment, check that
# every extra resolves (or installs), and run `decalmaps demo` there, outside the source tree.
# Removes what it made.
set -eu
cd "$(dirname "$0")/.."
SRC=$(pwd)
BUILD_PY=${BUILD_PY:-$SRC/.venv/bin/python}  # has `build` (the test extra)
PY=${PYTHON:-python3}                          # makes the fresh environment
EXTRAS=${CHECK_WHEEL_EXTRAS:-reservoir,movie,notebook,study}
tmp=$(mktemp -d "${TMPDIR:-/tmp}/decalmaps-wheel.XXXXXX")
trap 'rm -rf "$tmp"' EXIT INT TERM
say() { echo "check-wheel: $*"; }
fail() { echo "check-wheel: FAILED: $*" >&2; exit 1; }

say "building the sdist and the wheel"
"$BUILD_PY" -m build --outdir "$tmp/dist" "$SRC" >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "python -m build"; }
if grep -i "deprecat" "$tmp/build.log"; then fail "the build warns of a deprecation (above)"; fi
wheel=$(ls "$tmp"/dist/*.whl)
ls "$tmp"/dist/*.tar.gz >/dev/null || fail "no sdist"

# every data file of the source tree is in the wheel
"$BUILD_PY" -m zipfile -l "$wheel" | awk '{print $1}' | grep '^decalmaps/' | sort >"$tmp/in-wheel"
(cd src && ls decalmaps/py.typed decalmaps/render/wgsl/*.wgsl decalmaps/web/*) | sort >"$tmp/wanted"
missing=$(comm -23 "$tmp/wanted" "$tmp/in-wheel")
[ -z "$missing" ] || fail "package data missing from the wheel: $missing"
say "$(basename "$wheel"): $(wc -l <"$tmp/wanted") data files present"

# Installing every extra (JupyterLab, xtgeo, Dask, ...) took 14 minutes on a busy 2-core machine,
# so by default the extras are resolved (pip --dry-run: every requirement found, compatible and its
# metadata built) on top of the installed wheel; CHECK_WHEEL_ALL_EXTRAS=1 installs them.
"$PY" -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install -q --upgrade pip
if [ "${CHECK_WHEEL_ALL_EXTRAS:-0}" = 1 ]; then
    say "installing it with [$EXTRAS] into a fresh environment"
    "$tmp/venv/bin/python" -m pip install -q "$wheel[$EXTRAS]" || fail "pip install '$(basename "$wheel")[$EXTRAS]'"
else
    say "installing it into a fresh environment; resolving [$EXTRAS]"
    "$tmp/venv/bin/python" -m pip install -q "$wheel" || fail "pip install $(basename "$wheel")"
    "$tmp/venv/bin/python" -m pip install -q --dry-run "$wheel[$EXTRAS]" || fail "the extras [$EXTRAS] do not resolve"
fi

# from an empty folder with no PYTHONPATH: the installed package, not the clone's src/
mkdir "$tmp/run"
cd "$tmp/run"
where=$(env -u PYTHONPATH "$tmp/venv/bin/python" -c "import decalmaps; print(decalmaps.__file__)")
case "$where" in "$tmp/venv/"*) ;; *) fail "imported decalmaps from $where, not the installed wheel" ;; esac
env -u PYTHONPATH "$tmp/venv/bin/decalmaps" demo -o "$tmp/run/out/demo.png" --width 320 --height 256
head -c 8 "$tmp/run/out/demo.png" | od -An -c | grep -q "P   N   G" || fail "decalmaps demo wrote no PNG"
say "decalmaps demo ran from the installed wheel ($(wc -c <"$tmp/run/out/demo.png") bytes of PNG)"
