"""The straightforward telemetry ingest the issue anchors on (about 9,400 msg/s on this class of machine).

paho's callback validates each payload with pydantic and writes it to Redis with one HSET, synchronously; the
alerting variant also runs the fleet monitor on every sample and publishes what it raises, one by one.
"""

from __future__ import annotations

import threading
import time
from datetime import UTC, datetime
from typing import Any

import paho.mqtt.client as paho
import redis
from paho.mqtt.enums import CallbackAPIVersion
from wow_proto import topics
from wow_proto.events import Event
from wow_proto.telemetry import Telemetry
from wow_proto.timebase import gps_from_unix
from wow_telemetry.monitor import FleetMonitor


class NaiveIngest:
    def __init__(self, host: str, port: int, redis_url: str, prefix: str, *, alerts: bool = False) -> None:
        self.r = redis.Redis.from_url(redis_url)
        self.prefix, self.alerts = prefix, alerts
        self.monitor = FleetMonitor()
        self.count = 0
        self.ready = threading.Event()
        self.client = paho.Client(
            CallbackAPIVersion.VERSION2, client_id=f"naive-{prefix}", protocol=paho.MQTTv5
        )
        self.client.on_connect = self._on_connect
        self.client.on_message = self._on_message
        self.client.connect(host, port)
        self.client.loop_start()

    def _on_connect(self, client: paho.Client, *_: Any) -> None:
        client.subscribe(topics.all_vessels(topics.TopicKind.TELEMETRY), qos=0)
        self.ready.set()

    def _on_message(self, _c: paho.Client, _u: Any, msg: paho.MQTTMessage) -> None:
        sample = Telemetry.model_validate_json(msg.payload)
        self.r.hset(f"{self.prefix}:latest", sample.vessel_id, msg.payload)
        if self.alerts:
            for alert in self.monitor.telemetry(sample, float(gps_from_unix(time.time()))):
                ev = Event.of("telemetry", "naive", datetime.now(UTC), alert)
                self.client.publish(topics.event("telemetry", ev.kind), ev.model_dump_json(), qos=1)
        self.count += 1

    def close(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()
        self.r.close()
