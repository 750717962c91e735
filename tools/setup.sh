# Sourced by tools/test.sh, tools/demo.sh and .ci/run: installs the Debian 12 packages wavefit
# needs when (and only when) some are missing, then configures and builds into a build folder.

WAVEFIT_PACKAGES=(
  cmake g++ make pkg-config
  libeigen3-dev libceres-dev libsuitesparse-dev libgoogle-glog-dev libgflags-dev
  libgtest-dev libgmock-dev libbenchmark-dev liburdfdom-dev libtinyxml-dev nlohmann-json3-dev
  # zlib's crc32 for the .npz export (core/io/npz_writer.h).
  zlib1g-dev
  # MuJoCo 2.2 for `wavefit replay` (tools/replay/).
  libmujoco-dev
  python3 python3-numpy python3-matplotlib
  # The Python bindings (tools/python/) and their tests.
  pybind11-dev python3-dev python3-pytest
  # A one-node Slurm cluster for the job-array test (tools/slurm/local_cluster.sh).
  slurm-wlm munge
  # Headless Chromium and a font for the viewer's browser test (tools/viewer/test/).
  chromium fonts-dejavu-core
)
# The viewer's page is bundled with Node.js and npm (`wavefit view`, tools/viewer/): Debian's,
# unless a node with its own npm is already installed (Debian's npm would conflict with it). The
# build then installs the npm packages at the versions of tools/viewer/package-lock.json (npm ci).
command -v node >/dev/null && command -v npm >/dev/null || WAVEFIT_PACKAGES+=(nodejs npm)

# wavefit_install_packages PACKAGE...: apt-get installs those not yet installed.
wavefit_install_packages() {
  local missing=()
  local package
  for package in "$@"; do
    dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" ||
      missing+=("$package")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "wavefit: installing missing Debian packages: ${missing[*]}"
    if [ "$(id -u)" -ne 0 ]; then
      echo "wavefit: error: run as root to install packages (or install them: ${missing[*]})" >&2
      return 1
    fi
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends "${missing[@]}"
  fi
}

# wavefit_build BUILD_DIR [CMAKE_ARGS...]: configures (once) and builds with all cores.
wavefit_build() {
  local dir="$1"
  shift
  if [ ! -f "$dir/CMakeCache.txt" ] || [ $# -gt 0 ]; then
    cmake -S . -B "$dir" -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
  fi
  cmake --build "$dir" -j"$(nproc)"
}
