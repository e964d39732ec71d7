#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# test.sh: the README's test command. Sets up, builds and runs the whole suite:
#   1. the optimised build with -Werror (preset ci), every test;
#   2. the ASan+UBSan build (preset asan), every test;
#   3. valgrind memcheck on the fast unit tests and a short simulate (scripts/valgrind.sh);
#   4. the libFuzzer targets (preset fuzz), a bounded run each.
# Each CTest stage ends with CTest's summary line, the last one too (as the README says); any
# failure stops the script non-zero.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/bootstrap.sh
cmake --workflow --preset ci
cmake --workflow --preset asan
bash scripts/valgrind.sh build/ci
cmake --workflow --preset fuzz
