# Multi-stage image of the WetExplorer server on Debian 12, built with the
# project's own install script (the same one CI and the README use).
# No Docker engine runs on the development machines; what keeps the run
# stage right is that its package list is derived from the built binary
# (scripts/runtime-packages.sh), and CI's check-runtime-chroot test starts
# the binary in a bookworm chroot holding exactly that list.

FROM debian:bookworm AS build
WORKDIR /src
COPY scripts/install-deps.sh scripts/install-deps.sh
COPY web/package.json web/package-lock.json web/
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends ca-certificates \
 && ./scripts/install-deps.sh
COPY . .
RUN ./scripts/build.sh -DWE_BUILD_TESTS=OFF -DWE_BUILD_BENCH=OFF \
 && install -D build/wetexplorer /opt/wetexplorer/wetexplorer \
 && cp -r build/web /opt/wetexplorer/web \
 && cp -r config /opt/wetexplorer/config \
 && ./scripts/runtime-packages.sh build/wetexplorer > /opt/wetexplorer/runtime-packages.txt

FROM debian:bookworm-slim AS run
COPY --from=build /opt/wetexplorer/runtime-packages.txt /tmp/runtime-packages.txt
# The shared libraries the binary loads (and tzdata, which it reads as data).
RUN apt-get update -qq \
 && xargs -a /tmp/runtime-packages.txt apt-get install -y -qq --no-install-recommends tzdata \
 && rm -rf /var/lib/apt/lists/* /tmp/runtime-packages.txt \
 && useradd --system --home-dir /var/lib/wetexplorer --shell /usr/sbin/nologin wetexplorer \
 && install -d -o wetexplorer -g wetexplorer /var/lib/wetexplorer
COPY --from=build /opt/wetexplorer /opt/wetexplorer
USER wetexplorer
WORKDIR /var/lib/wetexplorer
VOLUME ["/var/lib/wetexplorer"]
EXPOSE 8080
# bash's /dev/tcp: the slim image has no curl.
HEALTHCHECK --interval=30s --timeout=5s --start-period=20s --retries=3 \
  CMD ["bash", "-c", "exec 3<>/dev/tcp/127.0.0.1/8080 && printf 'GET /healthz HTTP/1.0\\r\\nHost: localhost\\r\\n\\r\\n' >&3 && grep -q '\"status\":\"ok\"' <&3"]
ENTRYPOINT ["/opt/wetexplorer/wetexplorer", "serve", "--config", "/opt/wetexplorer/config/wetexplorer.yaml", \
            "--db", "/var/lib/wetexplorer/wetexplorer.db"]
