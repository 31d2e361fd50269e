# One robot's process: camera and localizer share frames in-process; the map comes from
# the map server (config/launch/map_server.yaml) over DDS. Images go out over DDS for the
# calibration process (config/launch/calibration.yaml) and any viewer.
#   ZENITH_ROBOT        the robot's namespace (default robot1)
#   ZENITH_CALIBRATION  the camera's camera_info YAML (default: the simulated 640x480)
#   ZENITH_ROBOT_FILE   the robot file with the camera mount (default: config/robots/default.yaml)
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
      frame_rate_hz: $(env ZENITH_FRAME_RATE_HZ 30)
      repeat: true
      publish_images: true
      image_rate_hz: 5
  - type: zenith::LocalizerComponent
    name: localizer
    parameters:
      calibration: $(env ZENITH_CALIBRATION $(dirname)/../calibration/sim_640x480.yaml)
      robot: $(env ZENITH_ROBOT_FILE $(dirname)/../robots/default.yaml)
