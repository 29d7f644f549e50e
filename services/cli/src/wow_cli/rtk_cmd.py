"""``wow rtk relay``: RTCM3 corrections from NTRIP or TCP to the fleet's broker."""

from __future__ import annotations

import asyncio
import time
from typing import Annotated

import typer

rtk_app = typer.Typer(no_args_is_help=True, help="RTK corrections.")


@rtk_app.command("relay")
def relay_cmd(
    source: Annotated[str, typer.Option(help="ntrip://user:pw@caster:2101/MOUNT or tcp://host:port")],
    broker: Annotated[str, typer.Option(help="mqtt://rtk-relay:password@host:port")],
    max_bytes_per_s: Annotated[float, typer.Option(help="Correction budget [bytes/s]")] = 4000.0,
    reconnect_s: Annotated[float, typer.Option(help="Wait before reconnecting to the source [s]")] = 2.0,
) -> None:
    """Relay corrections forever (reconnecting to the source), QoS 0, never retained."""
    asyncio.run(_run(source, broker, max_bytes_per_s, reconnect_s))


async def _run(source: str, broker: str, max_bytes_per_s: float, reconnect_s: float) -> None:
    from wow_kit.metrics import Metrics
    from wow_kit.mqtt import MqttClient
    from wow_operator.rtk import relay
    from wow_proto import topics

    mqtt = MqttClient(broker, client_id=f"rtk-relay-{int(time.time())}", metrics=Metrics("rtk"))
    await mqtt.start()
    await mqtt.wait_connected(15)
    while True:
        try:
            r = await relay(
                source, lambda c: mqtt.publish(topics.rtk(), c), time.time, max_bytes_per_s=max_bytes_per_s
            )
            typer.echo(f"source ended: {r.stream.frames} frames, {r.stream.crc_errors} CRC errors", err=True)
        except (OSError, ConnectionError, ValueError) as exc:
            typer.echo(f"source failed: {exc}", err=True)
        await asyncio.sleep(reconnect_s)
