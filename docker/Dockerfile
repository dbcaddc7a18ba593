# Multi-stage image of the WetExplorer server on Debian 12, built with the
# project's own install script (the same one CI and the README use).
# No Docker engine runs on the development machines: this file is kept
# correct by construction, not tested there.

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
 && cp -r config /opt/wetexplorer/config

FROM debian:bookworm-slim AS run
# Runtime libraries only (the -dev packages pull these in at build time).
RUN apt-get update -qq && apt-get install -y -qq --no-install-recommends \
      libyaml-cpp0.7 libspdlog1.10 libfmt9 libsqlite3-0 libgeographiclib23 libdate-tz3 tzdata \
 && rm -rf /var/lib/apt/lists/*
COPY --from=build /opt/wetexplorer /opt/wetexplorer
WORKDIR /var/lib/wetexplorer
VOLUME ["/var/lib/wetexplorer"]
EXPOSE 8080
ENTRYPOINT ["/opt/wetexplorer/wetexplorer", "serve", "--config", "/opt/wetexplorer/config/wetexplorer.yaml", \
            "--db", "/var/lib/wetexplorer/wetexplorer.db"]
