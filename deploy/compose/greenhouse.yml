# The greenhouse simulator: renders every camera of the scenario and publishes the truth. With one robot:
#   podman-compose -p greenhouse -f deploy/compose/robot.yml -f deploy/compose/greenhouse.yml up -d
# (robot.yml first: its services are up before the simulator starts the run)
# and a fleet as one project of this file beside N projects of robot.yml (README, "Deploy"). On a real
# robot the cameras are real (DAISY_CAMERA_SOURCE=device:N) and this file is not used.
# Environment: DAISY_IMAGE, DAISY_SCENARIO, DAISY_DDS, DAISY_DOMAIN, DAISY_NETWORK, DAISY_LAN as in robot.yml;
#   DAISY_SIM_RATE  simulated seconds per wall second
# The simulator plays the scenario and starts it again (restart) when it ends.
services:
  sim:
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
    command: daisy-sim --instance sim --rate ${DAISY_SIM_RATE:-1} --on-end exit
    healthcheck:
      test: ["CMD", "daisy", "health", "sim", "--timeout", "8"]
      interval: 5s
      timeout: 10s
      retries: 3
      start_period: 15s

networks:
  lan:
    name: ${DAISY_LAN:-daisy-lan}
