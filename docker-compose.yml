# docker compose up --build          (after: cp deploy/compose.env.example .env; edit; deploy/mosquitto/make-passwd.sh)
# docker compose up --scale planner=3 runs three planner workers on one job queue.

x-service: &service
  build:
    context: .
    dockerfile: deploy/Dockerfile.service
  restart: unless-stopped
  depends_on:
    mosquitto:
      condition: service_healthy
    redis:
      condition: service_healthy
  volumes:
    - wow-data:/data

services:
  mosquitto:
    image: eclipse-mosquitto:2
    restart: unless-stopped
    # The image runs the broker as its own unprivileged user "mosquitto".
    # 1883: the shore listener, on the compose network only. 1884: the fleet listener, the one boats reach
    # (put TLS in front of it in the field; see docs/security.md).
    ports:
      - "1884:1884"
    volumes:
      - ./deploy/mosquitto/mosquitto.conf:/mosquitto/config/mosquitto.conf:ro
      - ./deploy/mosquitto/acl-shore:/mosquitto/config/acl-shore:ro
      - ./deploy/mosquitto/acl-fleet:/mosquitto/config/acl-fleet:ro
      - ./deploy/mosquitto/passwd-shore:/mosquitto/config/passwd-shore:ro
      - ./deploy/mosquitto/passwd-fleet:/mosquitto/config/passwd-fleet:ro
      - mosquitto-data:/mosquitto/data
    environment:
      WOW_MQTT_SHORE_PASSWORD: ${WOW_MQTT_SHORE_PASSWORD:-}
    healthcheck:
      test: ["CMD-SHELL", "mosquitto_sub -h localhost -p 1883 -u wow-shore -P \"$$WOW_MQTT_SHORE_PASSWORD\" -t '$$SYS/broker/uptime' -C 1 -W 3"]
      interval: 5s
      timeout: 5s
      retries: 12

  redis:
    image: redis:7-alpine
    restart: unless-stopped
    # The password goes into a config file inside the container, not onto redis-server's command line.
    entrypoint: ["sh", "-c"]
    command:
      - >-
        umask 077 && printf 'requirepass %s\n' "$$WOW_REDIS_PASSWORD" > /tmp/redis.conf &&
        exec redis-server /tmp/redis.conf --appendonly yes --appendfsync always --dir /data
    environment:
      WOW_REDIS_PASSWORD: ${WOW_REDIS_PASSWORD:-}
    volumes:
      - redis-data:/data
    healthcheck:
      test: ["CMD-SHELL", "REDISCLI_AUTH=\"$$WOW_REDIS_PASSWORD\" redis-cli ping | grep -q PONG"]
      interval: 5s
      timeout: 3s
      retries: 12

  audio:
    <<: *service
    build:
      context: .
      dockerfile: deploy/Dockerfile.service
      args:
        SERVICE: audio
    environment:
      WOW_AUDIO_HOST: 0.0.0.0
      WOW_AUDIO_PORT: "8701"
      WOW_AUDIO_MQTT_URL: mqtt://mosquitto:1883
      WOW_AUDIO_MQTT_USERNAME: wow-shore
      WOW_AUDIO_MQTT_PASSWORD: ${WOW_MQTT_SHORE_PASSWORD:-}
      WOW_AUDIO_REDIS_URL: redis://:${WOW_REDIS_PASSWORD:-}@redis:6379/0
      WOW_AUDIO_API_TOKEN: ${WOW_API_TOKEN:-}
      WOW_AUDIO_AUTHOR_TOKEN: ${WOW_AUTHOR_TOKEN:-}
      WOW_AUDIO_VIEWER_TOKEN: ${WOW_VIEWER_TOKEN:-}
      WOW_AUDIO_SIGNING_KEY: ${WOW_SIGNING_KEY:-}
      WOW_AUDIO_DATA_DIR: /data/audio
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8701/readyz', timeout=3).status != 200)"]
      interval: 5s
      timeout: 5s
      retries: 12

  planner:
    <<: *service
    build:
      context: .
      dockerfile: deploy/Dockerfile.service
      args:
        SERVICE: planner
    environment:
      WOW_PLANNER_HOST: 0.0.0.0
      WOW_PLANNER_PORT: "8702"
      WOW_PLANNER_MQTT_URL: mqtt://mosquitto:1883
      WOW_PLANNER_MQTT_USERNAME: wow-shore
      WOW_PLANNER_MQTT_PASSWORD: ${WOW_MQTT_SHORE_PASSWORD:-}
      WOW_PLANNER_REDIS_URL: redis://:${WOW_REDIS_PASSWORD:-}@redis:6379/0
      WOW_PLANNER_API_TOKEN: ${WOW_API_TOKEN:-}
      WOW_PLANNER_AUTHOR_TOKEN: ${WOW_AUTHOR_TOKEN:-}
      WOW_PLANNER_VIEWER_TOKEN: ${WOW_VIEWER_TOKEN:-}
      WOW_PLANNER_SIGNING_KEY: ${WOW_SIGNING_KEY:-}
      WOW_PLANNER_DATA_DIR: /data/planner
      WOW_PLANNER_AUDIO_URL: http://audio:8701
      WOW_PLANNER_SHOWSTORE_URL: http://showstore:8703
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8702/readyz', timeout=3).status != 200)"]
      interval: 5s
      timeout: 5s
      retries: 12

  showstore:
    <<: *service
    build:
      context: .
      dockerfile: deploy/Dockerfile.service
      args:
        SERVICE: showstore
    environment:
      WOW_SHOWSTORE_HOST: 0.0.0.0
      WOW_SHOWSTORE_PORT: "8703"
      WOW_SHOWSTORE_MQTT_URL: mqtt://mosquitto:1883
      WOW_SHOWSTORE_MQTT_USERNAME: wow-shore
      WOW_SHOWSTORE_MQTT_PASSWORD: ${WOW_MQTT_SHORE_PASSWORD:-}
      WOW_SHOWSTORE_REDIS_URL: redis://:${WOW_REDIS_PASSWORD:-}@redis:6379/0
      WOW_SHOWSTORE_API_TOKEN: ${WOW_API_TOKEN:-}
      WOW_SHOWSTORE_AUTHOR_TOKEN: ${WOW_AUTHOR_TOKEN:-}
      WOW_SHOWSTORE_VIEWER_TOKEN: ${WOW_VIEWER_TOKEN:-}
      WOW_SHOWSTORE_SIM_TOKEN: ${WOW_SIM_TOKEN:-}
      WOW_SHOWSTORE_SIGNING_KEY: ${WOW_SIGNING_KEY:-}
      WOW_SHOWSTORE_DATA_DIR: /data/showstore
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8703/readyz', timeout=3).status != 200)"]
      interval: 5s
      timeout: 5s
      retries: 12

  telemetry:
    <<: *service
    build:
      context: .
      dockerfile: deploy/Dockerfile.service
      args:
        SERVICE: telemetry
    environment:
      WOW_TELEMETRY_HOST: 0.0.0.0
      WOW_TELEMETRY_PORT: "8704"
      WOW_TELEMETRY_MQTT_URL: mqtt://mosquitto:1883
      WOW_TELEMETRY_MQTT_USERNAME: wow-shore
      WOW_TELEMETRY_MQTT_PASSWORD: ${WOW_MQTT_SHORE_PASSWORD:-}
      WOW_TELEMETRY_REDIS_URL: redis://:${WOW_REDIS_PASSWORD:-}@redis:6379/0
      WOW_TELEMETRY_API_TOKEN: ${WOW_API_TOKEN:-}
      WOW_TELEMETRY_AUTHOR_TOKEN: ${WOW_AUTHOR_TOKEN:-}
      WOW_TELEMETRY_VIEWER_TOKEN: ${WOW_VIEWER_TOKEN:-}
      WOW_TELEMETRY_SIGNING_KEY: ${WOW_SIGNING_KEY:-}
      WOW_TELEMETRY_DATA_DIR: /data/telemetry
      WOW_TELEMETRY_SHOWSTORE_URL: http://showstore:8703
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8704/readyz', timeout=3).status != 200)"]
      interval: 5s
      timeout: 5s
      retries: 12

  operator:
    <<: *service
    build:
      context: .
      dockerfile: deploy/Dockerfile.service
      args:
        SERVICE: operator
    environment:
      WOW_OPERATOR_HOST: 0.0.0.0
      WOW_OPERATOR_PORT: "8705"
      WOW_OPERATOR_MQTT_URL: mqtt://mosquitto:1883
      WOW_OPERATOR_MQTT_USERNAME: wow-shore
      WOW_OPERATOR_MQTT_PASSWORD: ${WOW_MQTT_SHORE_PASSWORD:-}
      WOW_OPERATOR_REDIS_URL: redis://:${WOW_REDIS_PASSWORD:-}@redis:6379/0
      WOW_OPERATOR_API_TOKEN: ${WOW_API_TOKEN:-}
      WOW_OPERATOR_AUTHOR_TOKEN: ${WOW_AUTHOR_TOKEN:-}
      WOW_OPERATOR_VIEWER_TOKEN: ${WOW_VIEWER_TOKEN:-}
      WOW_OPERATOR_SIM_TOKEN: ${WOW_SIM_TOKEN:-}
      WOW_OPERATOR_SIGNING_KEY: ${WOW_SIGNING_KEY:-}
      WOW_OPERATOR_DATA_DIR: /data/operator
      WOW_OPERATOR_SHOWSTORE_URL: http://showstore:8703
      WOW_OPERATOR_TELEMETRY_URL: http://telemetry:8704
      # What the boats reach on shore WiFi; the compose-internal name means nothing to them.
      WOW_OPERATOR_SHOWSTORE_PUBLIC_URL: ${WOW_SHOWSTORE_PUBLIC_URL:-http://showstore:8703}
    healthcheck:
      test: ["CMD", "python", "-c", "import urllib.request,sys; sys.exit(urllib.request.urlopen('http://127.0.0.1:8705/readyz', timeout=3).status != 200)"]
      interval: 5s
      timeout: 5s
      retries: 12

  proxy:
    build:
      context: .
      dockerfile: deploy/Dockerfile.web
    restart: unless-stopped
    ports:
      - "${WOW_HTTP_PORT:-8080}:80"
    depends_on:
      audio:
        condition: service_healthy
      planner:
        condition: service_healthy
      showstore:
        condition: service_healthy
      telemetry:
        condition: service_healthy
      operator:
        condition: service_healthy
    healthcheck:
      test: ["CMD", "wget", "-q", "-O", "/dev/null", "http://127.0.0.1/"]
      interval: 5s
      timeout: 3s
      retries: 12

volumes:
  wow-data:
  redis-data:
  mosquitto-data:
