# A fleet on one DDS domain, one container per process, from the runtime image of
# docker/Dockerfile: the map server, three simulated robots (robot3 with another camera,
# 800x600 with a wider lens, and another mount) and, on request, a fourth robot, the web
# monitor and a checker. The network is internal (no route out) with its own subnet; Cyclone's default
# discovery (multicast on that network) finds the peers; config/cyclonedds-fleet.xml
# sends data by unicast and keeps a peer cut off for up to a minute (its lease).
# The map lives in a named volume: a restarted map server serves the same map under the
# same version.
#   docker build --network host -f docker/Dockerfile -t zenith .
#   docker-compose -f docker/compose.fleet.yaml up -d
#   docker-compose -f docker/compose.fleet.yaml run --rm checker \
#     zenith monitor --namespace robot3 --duration-s 20 --max-error-mm 5
#   docker-compose -f docker/compose.fleet.yaml --profile web up -d web
#     then open http://172.31.77.20:8080/ on the Docker host (its address on the bridge,
#     172.31.77.1, is inside the subnet, so the internal network lets it through)
#   docker-compose -f docker/compose.fleet.yaml --profile late --profile web down -v
# test/docker/fleet_test.sh (make docker-test) runs it with faults.
x-zenith: &zenith
  image: ${ZENITH_IMAGE:-zenith}
  stop_grace_period: 5s

x-robot-environment: &robot-environment
  ZENITH_DOMAIN_ID: "7"
  ZENITH_DDS_CONFIG: &dds-config /opt/zenith/share/zenith/config/cyclonedds-fleet.xml
  ZENITH_FRAME_RATE_HZ: "15"

services:
  map_server:
    <<: *zenith
    command: >
      sh -c "[ -f maps/map.yaml ] || cp /opt/zenith/share/zenith/config/maps/demo_warehouse.yaml maps/map.yaml;
             exec zenith_container /opt/zenith/share/zenith/config/launch/map_server.yaml"
    environment:
      ZENITH_DOMAIN_ID: "7"
      ZENITH_DDS_CONFIG: *dds-config
      ZENITH_MAP_FILE: /var/lib/zenith/maps/map.yaml
      ZENITH_ROBOTS: "robot1 robot2 robot3 robot4"
    volumes: [maps:/var/lib/zenith/maps]
    networks:
      fleet: {ipv4_address: 172.31.77.10}

  robot1:
    <<: *zenith
    command: zenith_container /opt/zenith/share/zenith/config/launch/robot.yaml
    environment: {<<: *robot-environment, ZENITH_ROBOT: robot1}
    networks:
      fleet: {ipv4_address: 172.31.77.11}

  robot2:
    <<: *zenith
    command: zenith_container /opt/zenith/share/zenith/config/launch/robot.yaml
    environment: {<<: *robot-environment, ZENITH_ROBOT: robot2}
    networks:
      fleet: {ipv4_address: 172.31.77.12}

  robot3:  # another camera model and mount
    <<: *zenith
    command: zenith_container /opt/zenith/share/zenith/config/launch/robot.yaml
    environment:
      <<: *robot-environment
      ZENITH_ROBOT: robot3
      ZENITH_CALIBRATION: /opt/zenith/share/zenith/config/calibration/sim_800x600_wide.yaml
      ZENITH_ROBOT_FILE: /opt/zenith/share/zenith/config/robots/offset_mount.yaml
    networks:
      fleet: {ipv4_address: 172.31.77.13}

  robot4:  # joins later: docker-compose up -d robot4
    <<: *zenith
    profiles: [late]
    command: zenith_container /opt/zenith/share/zenith/config/launch/robot.yaml
    environment: {<<: *robot-environment, ZENITH_ROBOT: robot4}
    networks:
      fleet: {ipv4_address: 172.31.77.14}

  web:  # the fleet in a browser (config/launch/web_monitor.yaml): docker-compose --profile web up -d web
    <<: *zenith
    profiles: [web]
    command: zenith_container /opt/zenith/share/zenith/config/launch/web_monitor.yaml
    environment:
      ZENITH_DOMAIN_ID: "7"
      ZENITH_DDS_CONFIG: *dds-config
      ZENITH_WEB_BIND: 0.0.0.0
      ZENITH_WEB_COMMANDS: "${ZENITH_WEB_COMMANDS:-false}"
    networks:
      fleet: {ipv4_address: 172.31.77.20}

  checker:  # a client: docker-compose run --rm checker zenith fleet check ... | zenith monitor ...
    <<: *zenith
    profiles: [tools]
    environment:
      ZENITH_DOMAIN_ID: "7"
      CYCLONEDDS_URI: file:///opt/zenith/share/zenith/config/cyclonedds-fleet.xml
    healthcheck: {disable: true}
    networks: [fleet]

networks:
  fleet:
    internal: true
    ipam:
      config: [{subnet: 172.31.77.0/24}]

volumes:
  maps: {}
