# One robot with a real camera: Aravis camera (GigE Vision or USB3 Vision) + localizer;
# the map comes from the map server over DDS. Copy and set your camera and calibration.
#   ZENITH_CAMERA       Aravis id, serial number or IP address (default: the first camera)
#   ZENITH_CALIBRATION  the camera's camera_info YAML (`zenith calibrate` or the component)
container:
  name: robot
  domain_id: $(env ZENITH_DOMAIN_ID 0)
  namespace: $(env ZENITH_ROBOT robot1)
libraries: [zenith_components]
components:
  - type: zenith::CameraComponent
    name: camera
    parameters:
      source: aravis
      camera: $(env ZENITH_CAMERA "")
      camera_config: $(dirname)/../cameras/gige_ir.yaml
      publish_images: true
      image_rate_hz: 2
  - type: zenith::LocalizerComponent
    name: localizer
    parameters:
      calibration: $(env ZENITH_CALIBRATION $(dirname)/../calibration/sim_640x480.yaml)
      robot: $(dirname)/../robots/default.yaml
  - type: zenith::CalibrationComponent
    name: calibration
    parameters:
      output_file: $(env ZENITH_CALIBRATION_OUT /var/lib/zenith/calibration.yaml)
