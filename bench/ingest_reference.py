"""The reference telemetry ingest: what a competent paho + redis-py user writes, in as many processes as ours.

Each process is a paho client on the same shared subscription as ours (`$share/…`), so the broker splits
the fleet between them. Its callback validates the payload with pydantic, checks the sample against the
active show with the same monitor (one sample at a time, as a callback sees it), and writes the latest
sample and the history entry to Redis in one pipeline; a sample is counted after that write, which is what
ours counts too (validated, scored and stored). What it leaves out: batching of any kind and the views ours
also stores. The alerting variant (as the latency bench runs it, in as many processes as ours) also
publishes what the monitor raises; each process has its own monitor, so both may raise the same alert, and
the bench takes the first.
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
from wow_proto.fleet import ActiveShow
from wow_proto.show_sampler import Show
from wow_proto.telemetry import Telemetry
from wow_proto.timebase import gps_from_unix
from wow_telemetry.monitor import FleetMonitor

HISTORY = 600


class NaiveIngest:
    def __init__(
        self,
        host: str,
        port: int,
        redis_url: str,
        prefix: str,
        *,
        alerts: bool = False,
        show_raw: bytes | None = None,
        group: str | None = None,
    ) -> None:
        self.r = redis.Redis.from_url(redis_url)
        self.prefix, self.alerts, self.group = prefix, alerts, group
        self.monitor = FleetMonitor()
        if show_raw is not None:
            show = Show.from_bytes(show_raw)
            self.monitor.set_show(
                show, ActiveShow(content_hash=show.header.content_hash, start_gps_time_s=0.0)
            )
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
        tele = topics.all_vessels(topics.TopicKind.TELEMETRY)
        client.subscribe(topics.shared(self.group, tele) if self.group else tele, qos=0)
        self.ready.set()

    def _on_message(self, _c: paho.Client, _u: Any, msg: paho.MQTTMessage) -> None:
        sample = Telemetry.model_validate_json(msg.payload)
        raised = self.monitor.telemetry(sample, float(gps_from_unix(time.time())))
        pipe = self.r.pipeline(transaction=False)
        pipe.hset(f"{self.prefix}:latest", sample.vessel_id, msg.payload)
        pipe.lpush(f"{self.prefix}:history:{sample.vessel_id}", msg.payload)
        pipe.ltrim(f"{self.prefix}:history:{sample.vessel_id}", 0, HISTORY - 1)
        pipe.execute()
        if self.alerts:
            for alert in raised:
                ev = Event.of("telemetry", "naive", datetime.now(UTC), alert)
                self.client.publish(topics.event("telemetry", ev.kind), ev.model_dump_json(), qos=1)
        self.count += 1

    def close(self) -> None:
        self.client.disconnect()
        self.client.loop_stop()
        self.r.close()


def worker(
    host: str,
    port: int,
    redis_url: str,
    prefix: str,
    show_raw: bytes,
    *,
    ready: Any,
    stop: Any,
    count: Any,
    alerts: bool = False,
) -> None:
    """One reference process (spawned): ingest until stop is set, then leave the count of samples stored."""
    naive = NaiveIngest(host, port, redis_url, prefix, alerts=alerts, show_raw=show_raw, group="naive")
    naive.ready.wait(10)
    ready.set()
    while not stop.wait(0.1):
        count.value = naive.count
    count.value = naive.count
    naive.close()
