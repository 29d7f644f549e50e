#!/usr/bin/env bash
# Write deploy/mosquitto/passwd from the secrets in .env (see deploy/compose.env.example).
# Vessel users are named by vessel id; pass the ids as arguments (default: vessel-01 … vessel-24).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
env_file="${ENV_FILE:-$here/../../.env}"
# shellcheck disable=SC1090
[ -f "$env_file" ] && . "$env_file"
: "${WOW_MQTT_SHORE_PASSWORD:?set WOW_MQTT_SHORE_PASSWORD}"
: "${WOW_MQTT_OPERATOR_PASSWORD:?set WOW_MQTT_OPERATOR_PASSWORD}"
: "${WOW_MQTT_VESSEL_PASSWORD:?set WOW_MQTT_VESSEL_PASSWORD}"
: "${WOW_MQTT_RTK_PASSWORD:?set WOW_MQTT_RTK_PASSWORD}"
out="$here/passwd"
rm -f "$out"; touch "$out"; chmod 600 "$out"
add() { mosquitto_passwd -b "$out" "$1" "$2"; }
add wow-shore "$WOW_MQTT_SHORE_PASSWORD"
add operator "$WOW_MQTT_OPERATOR_PASSWORD"
add rtk-relay "$WOW_MQTT_RTK_PASSWORD"
if [ "$#" -eq 0 ]; then set -- $(seq -f 'vessel-%02g' 1 24); fi
for vid in "$@"; do add "$vid" "$WOW_MQTT_VESSEL_PASSWORD"; done
echo "wrote $out ($(wc -l < "$out") users)"
