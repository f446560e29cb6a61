# One image for every daisy service; the service is the command (deploy/compose/*.yml).
#
#   podman build --pull=never -f docker/Dockerfile -t localhost/daisy .          # from source (target runtime)
#   podman build --pull=never -f docker/Dockerfile --target runtime-prebuilt -t localhost/daisy DIR
#       DIR holds deploy/ and dist/ from docker/collect-runtime.sh (executables built outside, as tests/deploy does)
#
# debian:bookworm without a registry: tests/deploy/README.md says how to make it locally.

# --- build: the packages of scripts/debian-packages.txt, a Release build, then docker/collect-runtime.sh.
FROM debian:bookworm AS build
COPY scripts/debian-packages.txt scripts/install-deps.sh /src/scripts/
RUN /src/scripts/install-deps.sh && rm -rf /var/lib/apt/lists/*
COPY . /src
RUN cmake -S /src -B /build -G Ninja -DCMAKE_BUILD_TYPE=Release -DDAISY_BUILD_BENCHMARKS=OFF \
 && cmake --build /build -j "$(nproc)" --target daisy daisy-sim daisy-camera daisy-feature daisy-homography \
      daisy-fusion daisy-servo \
 && /src/docker/collect-runtime.sh /build/bin /dist

# --- runtime-base: daisy's data and an unprivileged user. The executables and exactly the libraries they
# load (collect-runtime.sh) are copied in by the two targets below: installing Debian's runtime packages
# instead brings Qt, Mesa and LLVM through OpenCV's dependencies (an image of 1.08 GB instead of 0.5).
FROM debian:bookworm AS runtime-base
RUN useradd --system --uid 10001 --user-group --create-home --home-dir /var/lib/daisy daisy \
 && mkdir -p /var/lib/daisy/maps && chown daisy:daisy /var/lib/daisy/maps \
 && echo /opt/daisy/lib > /etc/ld.so.conf.d/daisy.conf
COPY deploy/scenarios /usr/share/daisy/scenarios
COPY deploy/compose/network /etc/daisy/network
ENV PATH=/opt/daisy/bin:$PATH
WORKDIR /var/lib/daisy
CMD ["daisy", "--help"]

# --- runtime-prebuilt: dist/ of the context.
FROM runtime-base AS runtime-prebuilt
COPY dist/ /opt/daisy/
RUN ldconfig
USER daisy

# --- runtime (the default): dist/ of the build stage.
FROM runtime-base AS runtime
COPY --from=build /dist/ /opt/daisy/
RUN ldconfig
USER daisy
