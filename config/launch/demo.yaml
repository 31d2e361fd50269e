# The demo: the whole pipeline in one container. A simulated robot drives one loop under
# config/maps/demo_warehouse.yaml; the mapper serves the map over DDS (the localizer takes
# it from there, as a fleet's robots do). `make demo` runs it with `zenith monitor`.
#   ZENITH_DEMO_DIR     where the mapper keeps its map file (the demo copies the map there)
#   ZENITH_DOMAIN_ID    DDS domain (default 0)
container:
  name: demo
  domain_id: $(env ZENITH_DOMAIN_ID 0)
  dds_config: $(dirname)/../cyclonedds-loopback.xml
  namespace: robot1
libraries: [zenith_components]
components:
  - type: zenith::MapperComponent
    name: mapper
    autostart: inactive            # serving the map; activate it to map
    parameters:
      map_file: $(env ZENITH_DEMO_DIR /tmp/zenith-demo)/map.yaml
      calibration: $(dirname)/../calibration/sim_640x480.yaml
      robot: $(dirname)/../robots/default.yaml
  - type: zenith::CameraComponent
    name: camera
    parameters:
      source: sim
      map: $(dirname)/../maps/demo_warehouse.yaml
      calibration: $(dirname)/../calibration/sim_640x480.yaml
      robot: $(dirname)/../robots/default.yaml
      trajectory: loop
      speed_mps: 0.5
      frame_rate_hz: $(env ZENITH_FRAME_RATE_HZ 30)
      laps: 1
      publish_images: true
      image_rate_hz: 2
  - type: zenith::LocalizerComponent
    name: localizer
    parameters:
      calibration: $(dirname)/../calibration/sim_640x480.yaml
      robot: $(dirname)/../robots/default.yaml
  - type: zenith::CalibrationComponent
    name: calibration
    parameters:
      output_file: $(env ZENITH_DEMO_DIR /tmp/zenith-demo)/calibration.yaml
