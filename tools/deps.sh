#!/usr/bin/env bash
# Install the build dependencies of ihsim when they are missing (Debian/Ubuntu).
# Idempotent: does nothing when every header, library and tool is already present.
set -eu
need=()
[ -f /usr/include/cvode/cvode.h ] && [ -f /usr/include/kinsol/kinsol.h ] || need+=(libsundials-dev)
[ -f /usr/include/ini.h ] || need+=(libinih-dev)
ls /usr/lib/*/liblapack.so >/dev/null 2>&1 || [ -e /usr/lib/liblapack.so ] || need+=(liblapack-dev)
command -v cc >/dev/null 2>&1 || need+=(gcc)
command -v make >/dev/null 2>&1 || need+=(make)
if [ "${IHSIM_WITH_GNUPLOT:-0}" = 1 ]; then
  command -v gnuplot >/dev/null 2>&1 || need+=(gnuplot-nox fonts-dejavu-core)
fi
[ ${#need[@]} -eq 0 ] && exit 0
echo "deps: installing ${need[*]} (Debian packages)" >&2
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${need[@]}" >&2
