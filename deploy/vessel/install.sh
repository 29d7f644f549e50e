#!/usr/bin/env bash
# Install the vessel agent on a Raspberry Pi OS Bookworm boat (arm64, Pi 4 or Pi 5): a venv with only the
# agent's own dependencies and the kernel-device bindings (no shore packages), the systemd unit, the
# config skeleton, and the device overlays in /boot/firmware/config.txt (with --overlays).
# Run as root from a checkout, or with WHEELS=dir pointing at prebuilt wheels (wow-proto, wow-vessel-agent).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
prefix=/opt/wow-vessel
etc=/etc/wow-vessel
state=/var/lib/wow-vessel
boot=/boot/firmware/config.txt

overlays=0
for arg in "$@"; do
  case "$arg" in
    --overlays) overlays=1 ;;
    *) echo "usage: install.sh [--overlays]" >&2; exit 2 ;;
  esac
done

if [ "$(id -u)" -ne 0 ]; then echo "install.sh: run as root" >&2; exit 1; fi
. /etc/os-release
[ "${VERSION_CODENAME:-}" = "bookworm" ] || echo "install.sh: this is ${PRETTY_NAME:-unknown}, not Bookworm; going on" >&2

# Build tools for spidev and gpiod (their arm64 wheels are not always on PyPI), and the GPIO group rules.
apt-get update -q
apt-get install -y -q python3-venv python3-dev gcc pps-tools i2c-tools

id -u wow >/dev/null 2>&1 || useradd --system --home "$state" --shell /usr/sbin/nologin wow
for g in gpio spi i2c dialout; do getent group "$g" >/dev/null && usermod -aG "$g" wow; done
install -d -o wow -g wow -m 0750 "$state" "$state/shows"
install -d -m 0750 -g wow "$etc"

python3 -m venv "$prefix/venv"
if [ -n "${WHEELS:-}" ]; then
  "$prefix/venv/bin/pip" install --no-index --find-links "$WHEELS" "wow-vessel-agent[pi]"
else
  "$prefix/venv/bin/pip" install "$root/proto" "$root/vessel-agent[pi]"
fi

if [ ! -f "$etc/agent.toml" ]; then
  install -m 0640 -g wow "$here/agent.toml.example" "$etc/agent.toml"
  echo "install.sh: edit $etc/agent.toml (vessel_id, broker, site_origin, home point)" >&2
fi
for secret in mqtt.password fleet.key; do
  [ -f "$etc/$secret" ] || { install -m 0640 -g wow /dev/null "$etc/$secret"; echo "install.sh: put the $secret in $etc/$secret" >&2; }
done

# The overlays the wiring needs (deploy/vessel/README.md explains each). Appended once, never edited.
want=(
  "enable_uart=1"
  "dtparam=i2c_arm=on"
  "dtparam=spi=on"
  "dtoverlay=spi1-1cs,cs0_pin=16"
  "dtoverlay=pps-gpio,gpiopin=4"
  "dtoverlay=i2c-pwm-pca9685a,addr=0x41"
  "dtoverlay=pwm,pin=12,func=4"
)
missing=()
for line in "${want[@]}"; do grep -qxF "$line" "$boot" 2>/dev/null || missing+=("$line"); done
if [ "${#missing[@]}" -gt 0 ]; then
  if [ "$overlays" -eq 1 ]; then
    { echo ""; echo "# Way of Water vessel devices (install.sh)"; printf '%s\n' "${missing[@]}"; } >> "$boot"
    echo "install.sh: added to $boot: ${missing[*]}; reboot, then run: wow-vessel selftest" >&2
  else
    echo "install.sh: $boot lacks: ${missing[*]} (rerun with --overlays to add them)" >&2
  fi
fi
# The serial console must not share the GNSS UART.
if grep -q "console=serial0" /boot/firmware/cmdline.txt 2>/dev/null; then
  echo "install.sh: the serial console is on the GNSS UART; turn it off: raspi-config nonint do_serial_cons 1" >&2
fi

ln -sf "$prefix/venv/bin/wow-vessel" /usr/local/bin/wow-vessel
install -m 0644 "$here/wow-vessel.service" /etc/systemd/system/wow-vessel.service
systemctl daemon-reload
systemctl enable wow-vessel.service
echo "install.sh: done. At the dock: wow-vessel selftest --spin; then: systemctl start wow-vessel" >&2
