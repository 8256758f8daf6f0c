#!/usr/bin/env bash
# The peers (MuJoCo, Pinocchio) on the paper's 3-RRR, in instructions per call
# (valgrind --tool=callgrind), one line per figure: `<id> <instructions per call>`.
#
#   benches/peers/run.sh                 # every figure
#   benches/peers/run.sh pinocchio/      # the ids that start with pinocchio/
#   benches/peers/run.sh --time          # wall time per call instead (median of 31 repeats)
#   benches/peers/run.sh --check         # the states, constraint residuals, joint accelerations
#
# It makes a venv in $PEERS_DIR (default /tmp/rrr3-peers), pip-installs the pinned wheels
# (MUJOCO_VERSION and PIN_VERSION override them; the performance issue's figures were taken
# with MuJoCo 4.0.1), and compiles mujoco_bench.c against the mujoco wheel's include/ and
# libmujoco.so, and pinocchio_bench.cpp header-only (-O3 -DNDEBUG) against the headers that
# the cmeel wheels ship (pinocchio, boost, eigen). The Pinocchio compile takes 2-4 minutes
# and is redone only when a source changes. Needs python3.11 (or python3), gcc, g++,
# valgrind. Each count is (I(N2) - I(N1)) / (N2 - N1) over the calls inside the function
# measured(), which --toggle-collect counts alone, so set-up cancels. See README.md.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
dir="${PEERS_DIR:-/tmp/rrr3-peers}"
MUJOCO_VERSION="${MUJOCO_VERSION:-4.1.0}"
PIN_VERSION="${PIN_VERSION:-4.1.0}"
EIGEN_VERSION="${EIGEN_VERSION:-3.4.1}"
mode=count filter=""
case "${1:-}" in
  --time) mode=time ;;
  --check) mode=check ;;
  *) filter="${1:-}" ;;
esac

py=$(command -v python3.11 || command -v python3)
mkdir -p "$dir/build"
if [ ! -x "$dir/venv/bin/python" ]; then
  "$py" -m venv "$dir/venv"
fi
stamp="$dir/venv/.installed-$MUJOCO_VERSION-$PIN_VERSION-$EIGEN_VERSION"
if [ ! -e "$stamp" ]; then
  "$dir/venv/bin/pip" install --quiet --disable-pip-version-check \
    "mujoco==$MUJOCO_VERSION" "pin==$PIN_VERSION" "libpinocchio==$PIN_VERSION" \
    "cmeel-eigen==$EIGEN_VERSION" >&2
  touch "$stamp"
fi
vpy="$dir/venv/bin/python"
mj=$("$vpy" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')
mjlib=$(ls "$mj"/libmujoco.so.* | head -1)
cm=$("$vpy" -c 'import sysconfig, os; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix"))')
[ -f "$cm/include/pinocchio/algorithm/constrained-dynamics.hpp" ] \
  || { echo "run.sh: no Pinocchio headers under $cm" >&2; exit 2; }
[ -d "$cm/include/eigen3" ] || { echo "run.sh: no Eigen headers under $cm/include/eigen3" >&2; exit 2; }

# Build a binary when it is missing or older than one of its sources, and only if the
# filter can select one of its ids.
want() { [[ "$1" == "$filter"* || "$filter" == "$1"* ]]; }
stale() { local out=$1; shift; [ ! -x "$out" ] && return 0; for s; do [ "$s" -nt "$out" ] && return 0; done; return 1; }
mjbin="$dir/build/mujoco_bench-$MUJOCO_VERSION"
if want mujoco/ && stale "$mjbin" "$here/mujoco_bench.c" "$here/paper_state.h"; then
  gcc -O2 -std=c11 -D_POSIX_C_SOURCE=200809L -I"$mj/include" -I"$here" \
    "$here/mujoco_bench.c" -o "$mjbin" "$mjlib" -Wl,-rpath,"$mj" -lm
fi
pinbin="$dir/build/pinocchio_bench-$PIN_VERSION"
if want pinocchio/ && stale "$pinbin" "$here/pinocchio_bench.cpp" "$here/paper_state.h"; then
  echo "run.sh: compiling pinocchio_bench.cpp (header-only Pinocchio, a few minutes)" >&2
  g++ -std=c++17 -O3 -DNDEBUG -w \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -I"$cm/include" -I"$cm/include/eigen3" -I"$here" \
    "$here/pinocchio_bench.cpp" -o "$pinbin"
fi
xml="$here/rrr3.xml"

case "$mode" in
  time)
    "$mjbin" "$xml" time
    "$pinbin" time
    exit 0 ;;
  check)
    "$mjbin" "$xml" check
    "$pinbin" check
    "$vpy" "$here/sanity_check.py"
    exit 0 ;;
esac

command -v valgrind >/dev/null || { echo "run.sh: valgrind is not installed" >&2; exit 2; }
collected() {
  valgrind --tool=callgrind --callgrind-out-file=/dev/null --toggle-collect='measured*' "$@" 2>&1 >/dev/null \
    | sed -n 's/.*Collected : \([0-9]*\).*/\1/p' | tail -1
}
per_call() { # id n1 n2 command...
  local id=$1 n1=$2 n2=$3; shift 3
  [[ "$id" == "$filter"* ]] || return 0
  local i1 i2
  i1=$(collected "$@" "$n1")
  i2=$(collected "$@" "$n2")
  echo "$id $(( (i2 - i1 + (n2 - n1) / 2) / (n2 - n1) ))"
}
for c in mj_forward mj_step_rk4 mj_forward_rest mj_step_rk4_rest; do
  per_call "mujoco/$c" 1000 2000 "$mjbin" "$xml" count "$c"
done
for c in constraintDynamics aba lcaba constraintDynamics_rest aba_rest lcaba_rest; do
  per_call "pinocchio/$c" 1000 2000 "$pinbin" count "$c"
done
