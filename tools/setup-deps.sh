#!/usr/bin/env bash
# Installs every system package dynstab needs to build, test and report, with
# apt-get (Debian 12). Idempotent: a second run finds everything present and
# only refreshes the package lists when something is missing.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  liblua5.4-dev            # embedded interpreter
  libsundials-dev          # CVODES 6.4
  coinor-libipopt-dev      # Ipopt 3.11 (EPL-1.0)
  libnlopt-dev             # NLopt 2.7
  liblapacke-dev libopenblas-dev
  librandom123-dev         # Philox counter-based streams
  libsqlite3-dev
  sqlite3                  # tests only: the bad-input corpus damages stores with the sqlite3 shell
  clang                    # tests only: the libFuzzer harnesses (store and file readers; skipped without it)
  libedit-dev              # REPL line editing (BSD licence, not GNU readline)
  libcjson-dev             # JSON (MIT)
  libudunits2-dev          # unit strings of measured files to SI (UCAR licence, BSD-like)
  openmpi-bin libopenmpi-dev   # optional distributed campaigns
  tmux                     # REPL tests drive a real terminal
  chromium                 # report tests render the HTML headless
  libcmark-dev             # CommonMark prose in reports (BSD-2)
  libxml2-utils            # xmllint: report tests check the SVG/XHTML is well formed
  valgrind
  libclang-rt-14-dev       # tests only: libFuzzer runtime (fuzz harnesses of the file readers)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
top=$(cd "$(dirname "$0")/.." && pwd)
kiss_dir="$top/third_party/kissfft"

if [ ${#missing[@]} -eq 0 ] && [ -f "$kiss_dir/kiss_fftr.c" ]; then
  echo "setup-deps: all ${#packages[@]} packages and the kissfft source present"
  exit 0
fi

# Debian's kissfft binary package is single precision only; dynstab needs
# double, so the build compiles kissfft's (BSD-3) source from Debian's source
# package with kiss_fft_scalar=double. That needs the deb-src index.
src_list=/etc/apt/sources.list.d/dynstab-src.sources
if [ ! -f "$src_list" ]; then
  $SUDO tee "$src_list" >/dev/null <<'SRC'
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: bookworm
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
fi

$SUDO apt-get update -q
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup-deps: installing ${missing[*]}"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if [ ! -f "$kiss_dir/kiss_fftr.c" ]; then
  tmp=$(mktemp -d)
  (cd "$tmp" && apt-get source --download-only kissfft >/dev/null 2>&1)
  orig=$(ls "$tmp"/kissfft_*.orig.tar.* | head -n 1)
  mkdir -p "$tmp/x"
  tar -xf "$orig" -C "$tmp/x"
  rm -rf "$kiss_dir.partial"
  mkdir -p "$top/third_party"
  mv "$tmp"/x/kissfft-* "$kiss_dir.partial"
  mv "$kiss_dir.partial" "$kiss_dir"
  rm -rf "$tmp"
  echo "setup-deps: kissfft source in third_party/kissfft"
fi
