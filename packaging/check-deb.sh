#!/usr/bin/env bash
# Builds the .deb and .tar.gz from a configured build folder, checks the .deb's contents, installs
# it with apt and runs the installed programs' --version. Usage: packaging/check-deb.sh BUILD_DIR
set -euo pipefail
build="${1:?usage: check-deb.sh BUILD_DIR}"
(cd "$build" && rm -f tetdrill_*.deb tetdrill-*.tar.gz && cpack -G "DEB;TGZ")
deb="$(ls "$build"/tetdrill_*.deb)"
echo "package: $deb"
depends="$(dpkg-deb -f "$deb" Depends)"
echo "Depends: $depends"
# The EGL runtime of the headless renderer: libglvnd's libEGL (from dpkg-shlibdeps), Mesa's EGL
# vendor library and its software rasterizer (declared in packaging/CMakeLists.txt).
for p in libegl1 libegl-mesa0 libgl1-mesa-dri; do
  if ! grep -Eq "(^|, )$p( |,|$)" <<<"$depends"; then
    echo "check-deb: $deb does not depend on $p" >&2
    exit 1
  fi
done
contents="$(dpkg-deb -c "$deb")"
for f in ./usr/bin/tetdrill ./usr/bin/tetdrill-gui \
         ./usr/share/applications/org.tetdrill.TetDrill.desktop \
         ./usr/share/icons/hicolor/scalable/apps/org.tetdrill.TetDrill.svg \
         ./usr/share/metainfo/org.tetdrill.TetDrill.metainfo.xml \
         ./usr/share/doc/tetdrill/LICENSE ./usr/share/doc/tetdrill/THIRD_PARTY_LICENSES \
         ./usr/lib/udev/rules.d/60-tetdrill-haptics.rules; do
  if ! grep -q " $f\$" <<<"$contents"; then
    echo "check-deb: $deb lacks $f" >&2
    exit 1
  fi
done
if command -v appstreamcli >/dev/null; then
  appstreamcli validate --no-net packaging/org.tetdrill.TetDrill.metainfo.xml
fi
desktop-file-validate packaging/tetdrill.desktop
export DEBIAN_FRONTEND=noninteractive
apt-get install -y -qq "$(realpath "$deb")"
/usr/bin/tetdrill --version
# The installed program renders with no X server (EGL), using only what the package pulled in.
shot="$(mktemp -d)/shot.png"
env -u DISPLAY /usr/bin/tetdrill render cube12 --size 320x240 --out "$shot"
test -s "$shot"
xvfb-run -a /usr/bin/tetdrill-gui --version
echo "check-deb: OK"
