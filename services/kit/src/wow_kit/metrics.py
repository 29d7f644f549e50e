"""Prometheus metrics, one registry per app so several apps can live in one process (tests)."""

from __future__ import annotations

from prometheus_client import CollectorRegistry, Counter, Gauge, Histogram, generate_latest


class Metrics:
    def __init__(self, service: str) -> None:
        self.registry = CollectorRegistry()
        self.service = service
        self.http_requests = Counter(
            "wow_http_requests_total", "HTTP requests", ["method", "route", "status"], registry=self.registry
        )
        self.mqtt_received = Counter(
            "wow_mqtt_received_total", "MQTT messages received", ["route"], registry=self.registry
        )
        self.mqtt_malformed = Counter(
            "wow_mqtt_malformed_total",
            "MQTT messages dropped as malformed",
            ["route"],
            registry=self.registry,
        )
        self.mqtt_dropped = Counter(
            "wow_mqtt_dropped_total",
            "MQTT messages dropped because the queue was full",
            registry=self.registry,
        )
        self.mqtt_handler_errors = Counter(
            "wow_mqtt_handler_errors_total", "MQTT handlers that raised", ["route"], registry=self.registry
        )
        self.mqtt_published = Counter(
            "wow_mqtt_published_total", "MQTT messages published", ["kind"], registry=self.registry
        )
        self.mqtt_connected = Gauge(
            "wow_mqtt_connected", "1 while connected to the broker", registry=self.registry
        )

    def counter(self, name: str, doc: str, labels: tuple[str, ...] = ()) -> Counter:
        return Counter(name, doc, list(labels), registry=self.registry)

    def gauge(self, name: str, doc: str, labels: tuple[str, ...] = ()) -> Gauge:
        return Gauge(name, doc, list(labels), registry=self.registry)

    def histogram(self, name: str, doc: str, buckets: tuple[float, ...]) -> Histogram:
        return Histogram(name, doc, buckets=buckets, registry=self.registry)

    def render(self) -> bytes:
        return generate_latest(self.registry)
