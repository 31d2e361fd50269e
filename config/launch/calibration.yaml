# Calibration in its own process: frames from a robot's Image topic, requests on
# rt/<robot>/zenith/calibration_request, results on .../calibration_result.
container:
  name: calibration
  domain_id: $(env ZENITH_DOMAIN_ID 0)
  dds_config: $(env ZENITH_DDS_CONFIG $(dirname)/../cyclonedds-loopback.xml)  # "" for Cyclone defaults
  namespace: $(env ZENITH_ROBOT robot1)
libraries: [zenith_components]
components:
  - type: zenith::CalibrationComponent
    name: calibration
    parameters:
      frames: dds
      output_file: $(env ZENITH_CALIBRATION_FILE /var/lib/zenith/calibration.yaml)
