# A robot that speaks StarGazer: camera + localizer + the StarGazer serial emulator, so
# robot software written for a Hagisonic StarGazer reads Zenith unchanged. The map comes
# from the map server over DDS (or set ZENITH_MAP to a file). Copy and set your camera:
# this one is the simulator (source: aravis for a GigE / USB3 camera, as robot_gige.yaml).
#   ZENITH_STARGAZER_DEVICE   the serial device (/dev/ttyUSB0), or pty:PATH (default
#                             pty:/tmp/zenith-stargazer: a pseudo-terminal linked there)
#   ZENITH_STARGAZER_DIALECT  two_id (firmware 03.x, default) or single_id (2.09)
#   ZENITH_CALIBRATION        the camera's camera_info YAML
#   ZENITH_ROBOT_FILE         the robot file with the camera mount
container:
  name: robot
  domain_id: $(env ZENITH_DOMAIN_ID 0)
  dds_config: $(env ZENITH_DDS_CONFIG $(dirname)/../cyclonedds-loopback.xml)  # "" for Cyclone defaults
  namespace: $(env ZENITH_ROBOT robot1)
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters:
      source: sim
      map: $(dirname)/../maps/demo_warehouse.yaml
      calibration: $(env ZENITH_CALIBRATION $(dirname)/../calibration/sim_640x480.yaml)
      robot: $(env ZENITH_ROBOT_FILE $(dirname)/../robots/default.yaml)
      frame_rate_hz: 30
      repeat: true
  - type: zenith::LocalizerComponent
    name: localizer
    parameters:
      calibration: $(env ZENITH_CALIBRATION $(dirname)/../calibration/sim_640x480.yaml)
      robot: $(env ZENITH_ROBOT_FILE $(dirname)/../robots/default.yaml)
      map: $(env ZENITH_MAP "")
  - type: zenith::StarGazerSerialComponent
    name: stargazer
    parameters:
      device: $(env ZENITH_STARGAZER_DEVICE pty:/tmp/zenith-stargazer)
      dialect: $(env ZENITH_STARGAZER_DIALECT two_id)
      angle_sign: -1            # +1 for maru-n/pyStargazer
      rate_hz: 10
