# docker compose -f docker/compose.yaml up --build
# The database lives in a named volume so it survives image upgrades.
services:
  wetexplorer:
    build:
      context: ..
      dockerfile: docker/Dockerfile
    ports:
      - "8080:8080"
    volumes:
      - wetexplorer-data:/var/lib/wetexplorer
    stop_signal: SIGTERM
    stop_grace_period: 10s
    restart: unless-stopped
volumes:
  wetexplorer-data:
