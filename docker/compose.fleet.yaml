# A fleet on one DDS domain, one container per process, from the image of docker/Dockerfile:
# the map server, two simulated robots, and a monitor following robot1.
#   docker build -f docker/Dockerfile -t zenith .
#   docker compose -f docker/compose.fleet.yaml up --abort-on-container-exit monitor
# The containers share a bridge network where Cyclone's default multicast discovery works,
# so no Cyclone XML is passed (CYCLONEDDS_URI unset); the map lives in a named volume, so
# restarting map_server serves the same map.
x-zenith: &zenith
  image: zenith
  working_dir: /src/zenith
  environment:
    ZENITH_DOMAIN_ID: "7"
    ZENITH_DDS_CONFIG: ""
  networks: [fleet]

services:
  map_server:
    <<: *zenith
    command: >
      sh -c "mkdir -p /var/lib/zenith &&
             ([ -f /var/lib/zenith/map.yaml ] || cp config/maps/demo_warehouse.yaml /var/lib/zenith/map.yaml) &&
             exec build/release/components/container/zenith_container config/launch/map_server.yaml"
    environment:
      ZENITH_DOMAIN_ID: "7"
      ZENITH_DDS_CONFIG: ""
      ZENITH_MAP_FILE: /var/lib/zenith/map.yaml
      ZENITH_ROBOTS: "robot1 robot2"
    volumes: [maps:/var/lib/zenith]
  robot1:
    <<: *zenith
    command: build/release/components/container/zenith_container config/launch/robot.yaml
    environment: {ZENITH_DOMAIN_ID: "7", ZENITH_DDS_CONFIG: "", ZENITH_ROBOT: robot1}
    depends_on: [map_server]
  robot2:
    <<: *zenith
    command: build/release/components/container/zenith_container config/launch/robot.yaml
    environment: {ZENITH_DOMAIN_ID: "7", ZENITH_DDS_CONFIG: "", ZENITH_ROBOT: robot2}
    depends_on: [map_server]
  monitor:
    <<: *zenith
    command: build/release/tools/zenith monitor --namespace robot1 --duration-s 60 --max-error-mm 5
    depends_on: [robot1]

networks:
  fleet: {}
volumes:
  maps: {}
