# Cross build for 64-bit ARM Linux (the vehicle's companion computer) with Debian's cross toolchain.
#
#   dpkg --add-architecture arm64 && apt-get update
#   apt-get install crossbuild-essential-arm64 libspdlog-dev:arm64 libfmt-dev:arm64 libyaml-cpp0.7:arm64 \
#                   libeigen3-dev libcli11-dev nlohmann-json3-dev
#   cmake -S . -B build/arm64 -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/aarch64-linux-gnu.cmake \
#         -DHIL_CONTROLLER_ONLY=ON [-Dyaml-cpp_DIR=DIR]
#   cmake --build build/arm64 --target hil-controller
#
# Debian's multiarch layout puts the arm64 libraries in /usr/lib/aarch64-linux-gnu next to the native
# ones, so no sysroot is needed: CMAKE_LIBRARY_ARCHITECTURE makes find_package look there first.
# Header-only, architecture-independent packages (Eigen, CLI11, nlohmann-json: Architecture all,
# Multi-Arch foreign) are used from the native install. libyaml-cpp-dev is not Multi-Arch in Debian 12: its arm64 variant
# would replace the native one, so `./hil build --target arm64` unpacks it (with `apt-get download` and
# `dpkg -x`) into build/arm64-deps and passes -Dyaml-cpp_DIR; docs/vehicle.md ("Cross build for
# arm64") says more.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(CMAKE_LIBRARY_ARCHITECTURE aarch64-linux-gnu)

set(CMAKE_C_COMPILER aarch64-linux-gnu-gcc)
set(CMAKE_CXX_COMPILER aarch64-linux-gnu-g++)

# Programs (cmake, pkg-config, ...) come from the build machine; libraries and packages only from the
# aarch64 locations (the root path "/" plus the library architecture) or the folders the user adds.
set(CMAKE_FIND_ROOT_PATH /usr/aarch64-linux-gnu)
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE BOTH)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE BOTH)

# How to run an aarch64 program on the build machine (try_run, tests): qemu-user with the cross
# toolchain's loader and libraries (Debian qemu-user-static; no binfmt_misc registration needed).
set(CMAKE_CROSSCOMPILING_EMULATOR qemu-aarch64-static -L /usr/aarch64-linux-gnu)
