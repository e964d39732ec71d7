#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# test_install.sh GEARDYN SOURCE_DIR: install the build into a temporary prefix, then build and
# run examples/minimal.c against it through pkg-config (the full library and the core) and the
# CMake package (the core), and check the installed files
set -u
bin=$1
src=$2
build=$(dirname "$bin")
pass=0
fail=0
check() {
  if eval "$1"; then pass=$((pass + 1)); else fail=$((fail + 1)); echo "FAIL: $2"; fi
}
w=$(mktemp -d)
trap 'rm -rf "$w"' EXIT

cmake --install "$build" --prefix "$w/prefix" > "$w/install.log" 2>&1
check "[ $? -eq 0 ]" "cmake --install (see $w/install.log)"
libdir=$(ls -d "$w"/prefix/lib* | head -n 1)
for f in bin/geardyn include/geardyn/geardyn.h include/geardyn/gd_version.h \
         share/man/man1/geardyn.1; do
  check "[ -f '$w/prefix/$f' ]" "installed $f"
done
check "[ -f '$libdir/pkgconfig/geardyn.pc' ]" "installed geardyn.pc"
check "[ -f '$libdir/pkgconfig/geardyn-core.pc' ]" "installed geardyn-core.pc"
check "ls '$libdir'/libgeardyn.* >/dev/null 2>&1" "installed libgeardyn"
check "ls '$libdir'/libgeardyn_core.* >/dev/null 2>&1" "installed libgeardyn_core"
check "[ -f '$libdir/cmake/geardyn/geardynConfig.cmake' ]" "installed the CMake package"

# a program built only from the installed headers, library and pkg-config file
export PKG_CONFIG_PATH="$libdir/pkgconfig"
check "[ \"\$(pkg-config --modversion geardyn)\" = \"\$('$w/prefix/bin/geardyn' --version | cut -d' ' -f2)\" ]" \
  "pkg-config version equals geardyn --version"
# a sanitizer build's library needs the same runtime in the program that links it
san=$(sed -n 's/^GD_SANITIZE:STRING=//p' "$build/CMakeCache.txt" 2>/dev/null)
sanflags=${san:+-fsanitize=$san}
cc -std=c11 $sanflags "$src/examples/minimal.c" $(pkg-config --cflags --libs --static geardyn) \
  -o "$w/minimal" 2> "$w/cc.log"
check "[ $? -eq 0 ]" "examples/minimal.c builds against the installed library (see cc.log)"
"$w/minimal" > "$w/minimal.out" 2>&1
check "[ $? -eq 0 ]" "examples/minimal.c runs"
check "grep -q '^k_m: ' '$w/minimal.out' && grep -q 'mesh force' '$w/minimal.out'" "minimal prints k_m and the state"

# the same program against the core, which needs GSL and LAPACKE only
corelibs=$(pkg-config --libs --static geardyn-core)
check "[ \"\$(pkg-config --modversion geardyn-core)\" = \"\$(pkg-config --modversion geardyn)\" ]" \
  "geardyn-core.pc has the version of geardyn.pc"
check "! echo ' $corelibs ' | grep -Eq -- '-l(fyaml|cjson|hdf5[a-z_]*|fftw3|geardyn) '" \
  "geardyn-core needs no libfyaml, cJSON, HDF5, FFTW or libgeardyn ($corelibs)"
cc -std=c11 $sanflags "$src/examples/minimal.c" $(pkg-config --cflags geardyn-core) $corelibs \
  -o "$w/minimal_core" 2> "$w/cc_core.log"
check "[ $? -eq 0 ]" "examples/minimal.c builds against the installed core (see cc_core.log)"
"$w/minimal_core" > "$w/minimal_core.out" 2>&1
check "[ $? -eq 0 ]" "examples/minimal.c runs, linked against the core"
check "cmp -s '$w/minimal.out' '$w/minimal_core.out'" "the core and the full library print the same"

# and through the CMake package: find_package(geardyn), target geardyn::geardyn_core
mkdir -p "$w/consumer"
printf '%s\n' 'cmake_minimum_required(VERSION 3.25)' 'project(consumer LANGUAGES C)' \
  'find_package(geardyn REQUIRED)' "add_executable(minimal \"$src/examples/minimal.c\")" \
  'target_link_libraries(minimal PRIVATE geardyn::geardyn_core)' > "$w/consumer/CMakeLists.txt"
cmake -S "$w/consumer" -B "$w/consumer/build" -DCMAKE_PREFIX_PATH="$w/prefix" \
  -DCMAKE_C_FLAGS="$sanflags" > "$w/consumer.log" 2>&1 &&
  cmake --build "$w/consumer/build" >> "$w/consumer.log" 2>&1
check "[ $? -eq 0 ]" "a CMake project builds minimal.c with geardyn::geardyn_core (see consumer.log)"
"$w/consumer/build/minimal" > "$w/minimal_cmake.out" 2>&1
check "cmp -s '$w/minimal.out' '$w/minimal_cmake.out'" "and it prints what the pkg-config build prints"

# the Python package: installed under the prefix with the shared library it loads, found
# from the package's own place (not the build tree); a sanitizer build's library cannot be
# loaded into an uninstrumented python3, so there only the files are checked
pysite=$(sed -n 's/^GD_PYTHON_INSTALL_DIR:STRING=//p' "$build/CMakeCache.txt" 2>/dev/null)
pydir="$w/prefix/${pysite:-lib/python3/dist-packages}"
if grep -q '^GD_BUILD_PYTHON:BOOL=ON' "$build/CMakeCache.txt" 2>/dev/null; then
  check "[ -f '$pydir/geardyn/__init__.py' ] && [ -f '$pydir/geardyn/_config.py' ] && [ -f '$pydir/geardyn/_layout.py' ]" \
    "installed the Python package into ${pysite:-lib/python3/dist-packages}/geardyn"
  check "ls '$libdir'/geardyn/libgeardyn.so.* >/dev/null 2>&1" "installed libgeardyn.so for the Python package"
  if [ -z "$san" ] && [ -x /usr/bin/python3 ]; then
    PYTHONPATH="$pydir" /usr/bin/python3 -c "
import os, geardyn
assert geardyn._config.LIBRARY.startswith('$w/prefix/'), geardyn._config.LIBRARY
assert os.path.exists(geardyn._config.LIBRARY)
print(geardyn.simulate(geardyn.Case(solver__duration=0.01)).summary['status'])" \
      > "$w/python.out" 2>&1
    check "[ \"\$(tail -n 1 '$w/python.out')\" = complete ]" \
      "the installed package loads the installed library and simulates (see python.out)"
  fi
fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
