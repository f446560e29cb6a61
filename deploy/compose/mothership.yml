# The mothership: its downward camera, feature, homography, fusion and servo services, and the simulator
# flying the drones by the servo's commands. One project:
#   podman-compose -p mothership -f deploy/compose/mothership.yml up -d     (or: docker compose ...)
# Environment: DAISY_IMAGE, DAISY_DDS, DAISY_DOMAIN, DAISY_NETWORK, DAISY_LAN as in robot.yml;
#   DAISY_SCENARIO  default /usr/share/daisy/scenarios/mothership.json (its camera is mother-down)
x-daisy: &daisy
  image: ${DAISY_IMAGE:-localhost/daisy:latest}
  restart: unless-stopped
  networks: [lan]
  environment:
    DAISY_DDS: ${DAISY_DDS:-fastdds}
    DAISY_DOMAIN: ${DAISY_DOMAIN:-0}
    DAISY_CONFIG: /etc/daisy/network/${DAISY_NETWORK:-compose}.toml
    DAISY_SCENARIO: ${DAISY_SCENARIO:-/usr/share/daisy/scenarios/mothership.json}
  volumes:
    - ./network:/etc/daisy/network:ro
x-health: &health
  interval: 5s
  timeout: 10s
  retries: 3
  start_period: 15s

services:
  camera:
    <<: *daisy
    command: daisy-camera --camera mother-down --instance camera/mother-down --source ${DAISY_CAMERA_SOURCE:-synthetic}
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "camera/mother-down", "--timeout", "8"]
  feature:
    <<: *daisy
    command: daisy-feature --camera mother-down --instance feature/mother-down
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "feature/mother-down", "--timeout", "8"]
  homography:
    <<: *daisy
    command: daisy-homography --vehicle mothership --instance homography/mothership
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "homography/mothership", "--timeout", "8"]
  fusion:
    <<: *daisy
    command: daisy-fusion --vehicle mothership --instance fusion/mothership
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "fusion/mothership", "--timeout", "8"]
  servo:
    <<: *daisy
    command: daisy-servo --instance servo
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "servo", "--timeout", "8"]
  sim:
    <<: *daisy
    command: daisy-sim --instance sim --on-end exit
    healthcheck:
      <<: *health
      test: ["CMD", "daisy", "health", "sim", "--timeout", "8"]

networks:
  lan:
    name: ${DAISY_LAN:-daisy-lan}
