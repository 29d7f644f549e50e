"""The vessel agent: show player, estimator, controller, failsafes and MQTT link. Runs on a Pi or in SITL."""
