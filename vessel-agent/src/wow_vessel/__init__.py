"""The vessel agent: show player, estimator, controller, failsafes and MQTT link. Runs on a Pi or in SITL."""

from importlib.metadata import PackageNotFoundError, version

try:
    __version__ = version("wow-vessel-agent")
except PackageNotFoundError:  # running from a source tree without installing
    __version__ = "0.0.0"
