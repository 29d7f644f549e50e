#!/usr/bin/env bash
# Write the broker's two password files from the secrets in .env (see deploy/compose.env.example):
#   passwd-shore: wow-shore, operator, rtk-relay (the shore listener)
#   passwd-fleet: one user per vessel, each with its OWN password (the fleet listener)
# A vessel's password is generated once into deploy/vessel/secrets/<vessel-id>/mqtt-password (0600) and
# copied onto that boat only. Pass the vessel ids as arguments (default: vessel-01 … vessel-24).
# Rotate one vessel: delete its secrets directory, re-run, copy the new file to the boat, restart the broker.
# Passwords reach mosquitto_passwd on its stdin, never on a command line.
set -euo pipefail
umask 077
here=$(cd "$(dirname "$0")" && pwd)
env_file="${ENV_FILE:-$here/../../.env}"
secrets="${SECRETS_DIR:-$here/../vessel/secrets}"
# shellcheck disable=SC1090
[ -f "$env_file" ] && . "$env_file"
: "${WOW_MQTT_SHORE_PASSWORD:?set WOW_MQTT_SHORE_PASSWORD}"
: "${WOW_MQTT_OPERATOR_PASSWORD:?set WOW_MQTT_OPERATOR_PASSWORD}"
: "${WOW_MQTT_RTK_PASSWORD:?set WOW_MQTT_RTK_PASSWORD}"
add() { printf '%s\n%s\n' "$3" "$3" | mosquitto_passwd "$1" "$2" >/dev/null; }
shore="$here/passwd-shore"; fleet="$here/passwd-fleet"
rm -f "$shore" "$fleet"; touch "$shore" "$fleet"; chmod 600 "$shore" "$fleet"
add "$shore" wow-shore "$WOW_MQTT_SHORE_PASSWORD"
add "$shore" operator "$WOW_MQTT_OPERATOR_PASSWORD"
add "$shore" rtk-relay "$WOW_MQTT_RTK_PASSWORD"
if [ "$#" -eq 0 ]; then set -- $(seq -f 'vessel-%02g' 1 24); fi
for vid in "$@"; do
  case "$vid" in *[!a-z0-9-]*|"") echo "bad vessel id: $vid" >&2; exit 2;; esac
  mkdir -p "$secrets/$vid"
  pw_file="$secrets/$vid/mqtt-password"
  if [ ! -s "$pw_file" ]; then
    head -c 24 /dev/urandom | base64 | tr -d '/+=\n' > "$pw_file"
    chmod 600 "$pw_file"
  fi
  add "$fleet" "$vid" "$(cat "$pw_file")"
done
echo "wrote $shore (3 users) and $fleet ($# vessels; their passwords under $secrets)"
