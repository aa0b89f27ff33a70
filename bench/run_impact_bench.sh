#!/usr/bin/env bash
# Cost of the impact experiment in shatter and in LAMMPS (BPM package), same
# sample, same number of steps, 2 cores each; prints the ratio of cost per
# bond-step. See bench/lammps/README.md.
#
# Usage: bench/run_impact_bench.sh [--steps S] [--warmup W] [--ranks N] [--rounds K] [--test-sample]
#                                  [--data FILE] [--skip-build] [--no-breaking] [-- SHATTER_ARGS...]
#   --steps S       timed steps (default 2000)
#   --warmup W      untimed steps before them, from the moment of impact (default 200)
#   --ranks N       MPI ranks of LAMMPS and threads of shatter compared (default 2)
#   --rounds K      time shatter, then LAMMPS, K times in turn (default 1) and print
#                   each round's ratio and their median: on a machine whose speed
#                   drifts, each ratio compares runs made minutes apart
#   --test-sample   don't run shatter: benchmark LAMMPS alone on a stand-in sample
#                   made by bench/lammps/make_test_sample.py (no ratio)
#   --data FILE     don't run shatter: benchmark LAMMPS alone on this data file
#   --skip-build    use the existing target/release/shatter
#   --no-breaking   LAMMPS bonds never break (bpm/rotational 'break no')
#   -- ARGS         passed on to `shatter bench impact`
# Environment: PYTHON (default python3) creates the virtualenv bench/.venv;
#   SHATTER (default target/release/shatter) is the shatter binary to time.
set -euo pipefail

LAMMPS_PIP_SPEC='lammps[mpi]==2025.7.22.4.0'
LAMMPS_VERSION='2025.7.22.4.0'

die() { echo "run_impact_bench.sh: error: $*" >&2; exit 1; }
say() { echo "== $*" >&2; }

repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bench="$repo/bench"
work="$bench/.work"
venv="$bench/.venv"

steps=2000
warmup=200
ranks=2
rounds=1
mode=shatter
data=""
build=1
lammps_extra=()
shatter_extra=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --steps) [[ $# -ge 2 ]] || die "--steps needs a value"; steps="$2"; shift 2 ;;
    --warmup) [[ $# -ge 2 ]] || die "--warmup needs a value"; warmup="$2"; shift 2 ;;
    --ranks) [[ $# -ge 2 ]] || die "--ranks needs a value"; ranks="$2"; shift 2 ;;
    --rounds) [[ $# -ge 2 ]] || die "--rounds needs a value"; rounds="$2"; shift 2 ;;
    --test-sample) mode=test; shift ;;
    --data) [[ $# -ge 2 ]] || die "--data needs a file"; mode=data; data="$2"; shift 2 ;;
    --skip-build) build=0; shift ;;
    --no-breaking) lammps_extra+=(--no-breaking); shift ;;
    --) shift; shatter_extra=("$@"); break ;;
    -h|--help) awk 'NR > 1 && !/^#/ { exit } NR > 1 { sub(/^# ?/, ""); print }' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) die "unknown argument '$1' (try --help)" ;;
  esac
done
[[ "$steps" =~ ^[1-9][0-9]*$ ]] || die "--steps must be a positive integer, got '$steps'"
[[ "$warmup" =~ ^[0-9]+$ ]] || die "--warmup must be an integer >= 0, got '$warmup'"
[[ "$ranks" =~ ^[1-9][0-9]*$ ]] || die "--ranks must be a positive integer, got '$ranks'"
[[ "$rounds" =~ ^[1-9][0-9]*$ ]] || die "--rounds must be a positive integer, got '$rounds'"
mkdir -p "$work"

# --- LAMMPS in a virtualenv -------------------------------------------------
python="${PYTHON:-python3}"
installed_version() {
  "$venv/bin/python" -c 'import importlib.metadata as m; print(m.version("lammps"))' 2>/dev/null || true
}
if [[ ! -x "$venv/bin/python" ]]; then
  command -v "$python" >/dev/null || die "no '$python' on PATH: install Python 3 (with venv) or set PYTHON"
  say "creating virtualenv bench/.venv"
  "$python" -m venv "$venv" || die "'$python -m venv' failed (on Debian: apt-get install python3-venv)"
fi
if [[ "$(installed_version)" != "$LAMMPS_VERSION" ]]; then
  say "installing $LAMMPS_PIP_SPEC into bench/.venv (log: bench/.work/pip.log)"
  if ! "$venv/bin/python" -m pip install "$LAMMPS_PIP_SPEC" >"$work/pip.log" 2>&1; then
    tail -20 "$work/pip.log" >&2
    die "pip install $LAMMPS_PIP_SPEC failed (full log: bench/.work/pip.log)"
  fi
fi
[[ -x "$venv/bin/lmp" ]] || die "the lammps wheel installed no 'lmp' in bench/.venv/bin"
[[ -x "$venv/bin/mpirun" ]] || die "no 'mpirun' in bench/.venv/bin: the [mpi] extra (mpich wheel) is missing"

# --- the sample and shatter's timing ----------------------------------------
run_py=("$venv/bin/python" "$bench/lammps/run.py" --ranks "$ranks" --warmup "$warmup" "${lammps_extra[@]+"${lammps_extra[@]}"}")
case "$mode" in
  test)
    data="$work/test_sample.data"
    say "writing the stand-in sample bench/.work/test_sample.data"
    "$venv/bin/python" "$bench/lammps/make_test_sample.py" "$data"
    say "LAMMPS on $ranks ranks, $warmup + $steps steps (no shatter run: no ratio)"
    "${run_py[@]}" "$data" --steps "$steps" --workdir "$work/lammps"
    exit 0
    ;;
  data)
    [[ -r "$data" ]] || die "cannot read the data file '$data'"
    say "LAMMPS on $ranks ranks, $warmup + $steps steps on $data (no shatter run: no ratio)"
    "${run_py[@]}" "$data" --steps "$steps" --workdir "$work/lammps"
    exit 0
    ;;
esac

command -v cargo >/dev/null || die "no cargo on PATH: install the Rust toolchain"
if [[ $build -eq 1 ]]; then
  say "cargo build --release -p shatter"
  (cd "$repo" && cargo build --release -p shatter) || die "cargo build failed"
fi
shatter="${SHATTER:-$repo/target/release/shatter}"
[[ -x "$shatter" ]] || die "no executable $shatter (drop --skip-build, or set SHATTER)"
if ! "$shatter" bench impact --help >/dev/null 2>&1; then
  die "this shatter has no 'bench impact' command yet; benchmark LAMMPS alone with --test-sample"
fi

data="$work/sample.data"
ratios=()
for round in $(seq 1 "$rounds"); do
  [[ $rounds -eq 1 ]] || say "round $round of $rounds"
  rm -f "$data"
  say "shatter bench impact --threads $ranks --steps $steps --warmup $warmup --export-lammps bench/.work/sample.data"
  "$shatter" bench impact --threads "$ranks" --steps "$steps" --warmup "$warmup" --export-lammps "$data" \
    "${shatter_extra[@]+"${shatter_extra[@]}"}" | tee "$work/shatter.out" \
    || die "shatter bench impact failed"
  [[ -s "$data" ]] || die "shatter wrote no data file at bench/.work/sample.data"
  line="$(grep -E "^SHATTER_BENCH .*threads=$ranks( |$)" "$work/shatter.out" | tail -1 || true)"
  [[ -n "$line" ]] || die "shatter printed no 'SHATTER_BENCH threads=$ranks ...' line (output: bench/.work/shatter.out)"
  shatter_steps="$(sed -n 's/.* steps=\([0-9]*\).*/\1/p' <<<"$line")"
  if [[ -n "$shatter_steps" && "$shatter_steps" != "$steps" ]]; then
    say "shatter ran $shatter_steps steps; LAMMPS runs the same"
    steps="$shatter_steps"
  fi

  # --- LAMMPS on the same sample -------------------------------------------
  say "LAMMPS on $ranks MPI ranks, $warmup + $steps steps (log: bench/.work/lammps/log.lammps)"
  "${run_py[@]}" "$data" --steps "$steps" --workdir "$work/lammps" --shatter-output "$work/shatter.out" \
    | tee "$work/lammps.out" || die "the LAMMPS run failed (log: bench/.work/lammps/log.lammps)"
  ratio="$(sed -n 's/^RATIO .* = \([0-9.e+-]*\) .*/\1/p' "$work/lammps.out" | tail -1)"
  [[ -n "$ratio" ]] && ratios+=("$ratio")
done
if [[ $rounds -gt 1 ]]; then
  [[ ${#ratios[@]} -eq $rounds ]] || die "only ${#ratios[@]} of $rounds rounds printed a ratio"
  median="$(printf '%s\n' "${ratios[@]}" | sort -g | awk '{ v[NR] = $1 } END { if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }')"
  echo "ROUNDS ratios = ${ratios[*]}; median = $median (shatter is ${median}x faster; $rounds rounds of shatter then LAMMPS)"
fi
