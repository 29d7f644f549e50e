from wow_kit.serve import serve

from wow_telemetry.app import create_app
from wow_telemetry.settings import TelemetrySettings

serve(create_app, TelemetrySettings)  # type: ignore[arg-type]
