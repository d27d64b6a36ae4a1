#!/usr/bin/env bash
# The README's two commands.
#
#   bash cmake/mrfluid.sh run [example arguments...]   install what is missing, build (Release)
#                                                        and run the main example
#   bash cmake/mrfluid.sh test                          install what is missing, build everything
#                                                        (Release) and run the whole test suite
#
# Debian 12 (or another apt-based system): the packages below are installed with apt-get when
# `dpkg-query` says they are missing (through sudo when not run as root). Set
# MRFLUID_SKIP_INSTALL=1 to skip that step on other systems. The build lives in build/release
# (the `release` preset of CMakePresets.json); MRFLUID_JOBS sets the build parallelism.
set -euo pipefail

# The example that `run` builds and runs (a target built from examples/<name>.cpp).
MAIN_EXAMPLE=paper_chain_formation

# What a build needs: compiler, build tools, the libraries tests/examples/benchmarks use; clang
# and its runtime libraries (libclang-rt-14-dev: libFuzzer and the sanitizers, only recommended
# by clang, hence named) for the clang++ header check and the scene-file fuzzer of .ci/run.
PACKAGES=(cmake g++ ninja-build libeigen3-dev doctest-dev libbenchmark-dev libcli11-dev
          nlohmann-json3-dev python3-matplotlib clang libclang-rt-14-dev)

root=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
build_dir="$root/build/release"
results_dir="$root/out/$MAIN_EXAMPLE"
jobs=${MRFLUID_JOBS:-$(nproc 2>/dev/null || echo 2)}

say() { printf '[mrfluid] %s\n' "$*"; }
die() { printf '[mrfluid] error: %s\n' "$*" >&2; exit 1; }

usage() {
  cat <<EOF
usage: bash cmake/mrfluid.sh run [example arguments...]
       bash cmake/mrfluid.sh test
  run   install missing packages, build in Release and run the main example ($MAIN_EXAMPLE)
  test  install missing packages, build everything in Release and run ctest
EOF
}

install_missing() {
  if [[ "${MRFLUID_SKIP_INSTALL:-0}" == 1 ]]; then
    say "MRFLUID_SKIP_INSTALL=1: not checking system packages"
    return
  fi
  if ! command -v dpkg-query >/dev/null 2>&1 || ! command -v apt-get >/dev/null 2>&1; then
    say "no dpkg/apt-get here: install by hand ${PACKAGES[*]} (or their equivalents)"
    return
  fi
  local missing=() p
  for p in "${PACKAGES[@]}"; do
    # `dpkg -s` also succeeds for removed packages whose configuration files remain.
    if [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null)" != "install ok installed" ]]; then
      missing+=("$p")
    fi
  done
  if [[ ${#missing[@]} -eq 0 ]]; then
    say "all required packages are installed"
    return
  fi
  local sudo=()
  if [[ $(id -u) -ne 0 ]]; then
    command -v sudo >/dev/null 2>&1 || die "not root and no sudo: install ${missing[*]} as root"
    sudo=(sudo)
  fi
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get update
  "${sudo[@]}" env DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
    "${missing[@]}"
}

configure() {
  say "configuring $build_dir (Release)"
  (cd "$root" && cmake --preset release)
}

cmd_run() {
  [[ -f "$root/examples/$MAIN_EXAMPLE.cpp" ]] ||
    die "examples/$MAIN_EXAMPLE.cpp does not exist: set MAIN_EXAMPLE in cmake/mrfluid.sh"
  install_missing
  configure
  say "building $MAIN_EXAMPLE"
  cmake --build "$build_dir" --target "$MAIN_EXAMPLE" -j "$jobs"
  # The results go to out/<example>/ unless the caller names another --output.
  local output_args=(--output "$results_dir") a
  for a in "$@"; do [[ $a == --output || $a == --output=* ]] && output_args=(); done
  say "running $MAIN_EXAMPLE $* (the paper's 0.3 T case by default; --help lists the flags)"
  local status=0
  (cd "$root" && "$build_dir/examples/$MAIN_EXAMPLE" "${output_args[@]}" "$@") || status=$?
  [[ $status -eq 0 ]] || die "$MAIN_EXAMPLE failed (exit status $status)"
  if [[ ${#output_args[@]} -gt 0 ]]; then
    local python_bin=/usr/bin/python3
    [[ -x $python_bin ]] || python_bin=python3
    "$python_bin" "$root/examples/plot_paper.py" "$results_dir" --figures "$results_dir/figures" ||
      say "plotting failed (needs matplotlib: apt-get install python3-matplotlib)"
    say "done. Results: $results_dir (timeseries.csv, snapshots/, manifest.json); pictures: $results_dir/figures"
  else
    say "done. Plot with: /usr/bin/python3 examples/plot_paper.py <your --output folder>"
  fi
}

cmd_test() {
  install_missing
  configure
  say "building everything"
  cmake --build "$build_dir" -j "$jobs"
  say "running the test suite"
  (cd "$build_dir" && ctest --output-on-failure -j2)
  say "all tests passed"
}

case "${1:-}" in
  run) shift; cmd_run "$@" ;;
  test) shift; [[ $# -eq 0 ]] || die "test takes no arguments"; cmd_test ;;
  -h | --help | help) usage ;;
  *) usage >&2; exit 2 ;;
esac
