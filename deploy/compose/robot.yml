# One vehicle's services, one container each. A fleet is N projects of this file:
#   VEHICLE=wmr1 podman-compose -p wmr1 -f deploy/compose/robot.yml up -d     (or: docker compose ...)
# Environment (defaults after :-):
#   VEHICLE         the vehicle's id in the scenario or site file; its cameras are VEHICLE-fwd and VEHICLE-rev
#   DAISY_IMAGE     the image (docker/Dockerfile)
#   DAISY_SCENARIO  scenario or site file in the container (/usr/share/daisy/scenarios holds daisy's own;
#                   mount yours)
#   DAISY_CAMERA_SOURCE  synthetic (rendered from the scenario, with a simulator on the LAN) or device:N
#                   (a V4L2 device, passed through with `devices:`; README, "On a real robot")
#   DAISY_DDS       fastdds or cyclonedds
#   DAISY_DOMAIN    DDS domain id
#   DAISY_NETWORK   compose, peers or discovery-server: which file of deploy/compose/network the services read
#   DAISY_LAN       the network every project of a site joins (created by the first project up)
x-daisy: &daisy
  image: ${DAISY_IMAGE:-localhost/daisy:latest}
  restart: unless-stopped
  networks: [lan]
  environment:
    DAISY_DDS: ${DAISY_DDS:-fastdds}
    DAISY_DOMAIN: ${DAISY_DOMAIN:-0}
    DAISY_CONFIG: /etc/daisy/network/${DAISY_NETWORK:-compose}.toml
    DAISY_SCENARIO: ${DAISY_SCENARIO:-/usr/share/daisy/scenarios/greenhouse-aisle.json}
  volumes:
    - ./network:/etc/daisy/network:ro
x-health: &health
  interval: 5s
  timeout: 10s
  retries: 3
  start_period: 15s

services:
  camera-fwd:
    <<: *daisy
    command: daisy-camera --camera ${VEHICLE:-wmr1}-fwd --instance camera/${VEHICLE:-wmr1}-fwd --source ${DAISY_CAMERA_SOURCE:-synthetic}
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "camera/${VEHICLE:-wmr1}-fwd", "--timeout", "8"]
  camera-rev:
    <<: *daisy
    command: daisy-camera --camera ${VEHICLE:-wmr1}-rev --instance camera/${VEHICLE:-wmr1}-rev --source ${DAISY_CAMERA_SOURCE:-synthetic}
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "camera/${VEHICLE:-wmr1}-rev", "--timeout", "8"]
  feature-fwd:
    <<: *daisy
    command: daisy-feature --camera ${VEHICLE:-wmr1}-fwd --instance feature/${VEHICLE:-wmr1}-fwd
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "feature/${VEHICLE:-wmr1}-fwd", "--timeout", "8"]
  feature-rev:
    <<: *daisy
    command: daisy-feature --camera ${VEHICLE:-wmr1}-rev --instance feature/${VEHICLE:-wmr1}-rev
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "feature/${VEHICLE:-wmr1}-rev", "--timeout", "8"]
  homography:
    <<: *daisy
    command: daisy-homography --vehicle ${VEHICLE:-wmr1} --instance homography/${VEHICLE:-wmr1}
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "homography/${VEHICLE:-wmr1}", "--timeout", "8"]
  fusion:
    <<: *daisy
    command: daisy-fusion --vehicle ${VEHICLE:-wmr1} --instance fusion/${VEHICLE:-wmr1} --map-file /var/lib/daisy/maps/${VEHICLE:-wmr1}.json
    volumes:
      - ./network:/etc/daisy/network:ro
      - maps:/var/lib/daisy/maps
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "fusion/${VEHICLE:-wmr1}", "--timeout", "8"]

networks:
  lan:
    name: ${DAISY_LAN:-daisy-lan}

volumes:
  maps:
    name: ${DAISY_LAN:-daisy-lan}-maps-${VEHICLE:-wmr1}
