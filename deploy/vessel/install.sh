#!/usr/bin/env bash
# Install the vessel agent on a Raspberry Pi OS boat: a venv with only the agent's own dependencies
# (no shore packages), the systemd unit, and the config skeleton. Run as root from a checkout or with
# WHEELS=dir pointing at prebuilt wheels (wow-proto and wow-vessel-agent).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
prefix=/opt/wow-vessel
etc=/etc/wow-vessel
state=/var/lib/wow-vessel

id -u wow >/dev/null 2>&1 || useradd --system --home "$state" --shell /usr/sbin/nologin wow
install -d -o wow -g wow -m 0750 "$state" "$state/shows"
install -d -m 0750 -g wow "$etc"

python3 -m venv "$prefix/venv"
if [ -n "${WHEELS:-}" ]; then
  "$prefix/venv/bin/pip" install --no-index --find-links "$WHEELS" wow-vessel-agent
else
  "$prefix/venv/bin/pip" install "$root/proto" "$root/vessel-agent"
fi
# The Pi drivers: only here, never in the agent's own dependency list (SITL runs without them).
"$prefix/venv/bin/pip" install pigpio spidev pyserial || echo "install.sh: Pi drivers unavailable; only SITL will run" >&2

if [ ! -f "$etc/agent.toml" ]; then
  install -m 0640 -g wow "$here/agent.toml.example" "$etc/agent.toml"
  echo "install.sh: edit $etc/agent.toml (vessel_id, broker, home point)" >&2
fi
for secret in mqtt.password fleet.key; do
  [ -f "$etc/$secret" ] || { install -m 0640 -g wow /dev/null "$etc/$secret"; echo "install.sh: put the $secret in $etc/$secret" >&2; }
done

install -m 0644 "$here/wow-vessel.service" /etc/systemd/system/wow-vessel.service
systemctl daemon-reload
systemctl enable wow-vessel.service
echo "install.sh: done; start with: systemctl start wow-vessel" >&2
