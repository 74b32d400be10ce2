#!/usr/bin/env bash
# Install check of the Debian package (CI, as root): build it, install it with dpkg -i, check that
# every file is in place and that systemd accepts the installed unit, then purge it and check that
# the binary is gone. Leaves the machine as it found it: the package purged, and the packmap user
# and group removed again when this check created them (a real removal keeps them, as Debian does).
# Works where systemd is not PID 1 (a container): the maintainer scripts then skip start and reload.
set -euo pipefail
cd "$(dirname "$0")/.."

if [ "$(id -u)" -ne 0 ]; then
  echo "check-deb.sh: run as root (it installs and removes the package)" >&2
  exit 1
fi
if dpkg-query -W -f='${Status}' packmap 2>/dev/null | grep -q 'install ok'; then
  echo "check-deb.sh: packmap is already installed; this check would remove it" >&2
  exit 1
fi

user_existed=no
getent passwd packmap >/dev/null && user_existed=yes
group_existed=no
getent group packmap >/dev/null && group_existed=yes

cleanup() {
  dpkg --purge packmap >/dev/null 2>&1 || true
  if [ "$user_existed" = no ] && getent passwd packmap >/dev/null; then userdel packmap; fi
  if [ "$group_existed" = no ] && getent group packmap >/dev/null; then groupdel packmap; fi
}
trap cleanup EXIT

echo "== build the package"
packaging/build-deb.sh
deb=$(ls -t target/debian/packmap_*.deb | head -n 1)
echo "$deb: $(du -h "$deb" | cut -f1)"

echo "== maintainer scripts"
scripts=$(mktemp -d)
dpkg-deb --ctrl-tarfile "$deb" | tar -x -C "$scripts"
for script in postinst prerm postrm; do
  sh -n "$scripts/$script"
  if grep -q '#DEBHELPER#' "$scripts/$script"; then
    echo "$script: cargo-deb left its token unreplaced" >&2
    exit 1
  fi
done
# cargo-deb replaces every token, comments included: one generated part means one sysusers call.
[ "$(grep -c '^ *systemd-sysusers ' "$scripts/postinst")" = 1 ] \
  || { echo "postinst runs systemd-sysusers more than once" >&2; exit 1; }
rm -r "$scripts"
echo "postinst, prerm, postrm: valid sh, one generated part each"

echo "== install"
dpkg -i "$deb"

echo "== installed files"
missing=0
for path in \
  /usr/bin/packmap \
  /usr/lib/systemd/system/packmap.service \
  /usr/lib/udev/rules.d/70-packmap.rules \
  /usr/lib/sysusers.d/packmap.conf \
  /usr/lib/modules-load.d/packmap.conf \
  /etc/packmap/packmap.toml \
  /usr/share/doc/packmap/README.md \
  /usr/share/doc/packmap/copyright \
  /usr/share/man/man1/packmap.1.gz \
  /usr/share/man/man1/packmap-log.1.gz \
  /usr/share/man/man1/packmap-status.1.gz \
  /usr/share/bash-completion/completions/packmap \
  /usr/share/zsh/vendor-completions/_packmap \
  /usr/share/fish/vendor_completions.d/packmap.fish; do
  if [ -s "$path" ]; then
    echo "ok $path"
  else
    echo "MISSING $path" >&2
    missing=1
  fi
done
[ "$missing" = 0 ]
dpkg-query -W -f='${Conffiles}\n' packmap | grep -q ' /etc/packmap/packmap.toml ' \
  || { echo "/etc/packmap/packmap.toml is not a conffile" >&2; exit 1; }
/usr/bin/packmap --version
man_dir=$(mktemp -d)
zcat /usr/share/man/man1/packmap-log.1.gz >"$man_dir/packmap-log.1"
grep -q '^\.TH packmap-log 1' "$man_dir/packmap-log.1" \
  || { echo "packmap-log.1.gz has no .TH packmap-log 1 line" >&2; exit 1; }
rm -r "$man_dir"
grep -q postprocess /usr/share/bash-completion/completions/packmap \
  || { echo "the bash completion does not know postprocess" >&2; exit 1; }
# The unit's Documentation= must resolve.
doc=$(sed -n 's|^Documentation=file://||p' /usr/lib/systemd/system/packmap.service)
[ -f "$doc" ] || { echo "Documentation=$doc is not installed" >&2; exit 1; }

echo "== postinst: user, group and enablement"
getent passwd packmap >/dev/null || { echo "systemd-sysusers did not create the packmap user" >&2; exit 1; }
id packmap
[ -L /etc/systemd/system/multi-user.target.wants/packmap.service ] \
  || { echo "packmap.service is not enabled" >&2; exit 1; }
echo "enabled: /etc/systemd/system/multi-user.target.wants/packmap.service"

echo "== systemd-analyze verify (the installed unit)"
verify=$(systemd-analyze verify --man=no /usr/lib/systemd/system/packmap.service 2>&1) \
  || { echo "$verify" >&2; exit 1; }
# verify exits 0 on "…, ignoring" complaints (tests/cli/systemd_units.rs): any output fails.
if [ -n "$verify" ]; then
  echo "$verify" >&2
  exit 1
fi
echo "systemd-analyze verify: no complaints"

echo "== remove: the binary goes, the edited config stays"
dpkg -r packmap
for path in /usr/bin/packmap /usr/lib/systemd/system/packmap.service \
  /usr/lib/udev/rules.d/70-packmap.rules /usr/share/man/man1/packmap.1.gz; do
  if [ -e "$path" ]; then
    echo "$path is still there after dpkg -r" >&2
    exit 1
  fi
done
[ -f /etc/packmap/packmap.toml ] || { echo "dpkg -r removed the conffile" >&2; exit 1; }
echo "removed: /usr/bin/packmap is gone, /etc/packmap/packmap.toml kept"

echo "== purge: the config and the enablement go too"
dpkg --purge packmap
for path in /etc/packmap /etc/systemd/system/multi-user.target.wants/packmap.service \
  /etc/systemd/system/packmap.service \
  /var/lib/systemd/deb-systemd-helper-enabled/packmap.service.dsh-also \
  /var/lib/systemd/deb-systemd-helper-masked/packmap.service; do
  if [ -e "$path" ] || [ -L "$path" ]; then
    echo "$path is still there after dpkg --purge" >&2
    exit 1
  fi
done
echo "purged: no /etc/packmap, no enablement or mask left"
echo "check-deb.sh: ok"
