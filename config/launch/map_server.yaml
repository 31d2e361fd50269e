# The fleet's map server: serves the map file on rt/zenith/landmark_map (transient-local)
# and, when activated (`zenith lifecycle mapper activate --namespace fleet`), builds the
# map from the observations of the robots listed in `namespaces`, each through its own
# camera_info and tf_static; `calibration` and `robot` serve robots that publish neither.
container:
  name: map_server
  domain_id: $(env ZENITH_DOMAIN_ID 0)
  dds_config: $(env ZENITH_DDS_CONFIG $(dirname)/../cyclonedds-loopback.xml)  # "" for Cyclone defaults
  namespace: fleet
libraries: [zenith_components]
components:
  - type: zenith::MapperComponent
    name: mapper
    autostart: $(env ZENITH_MAPPER_AUTOSTART inactive)
    parameters:
      map_file: $(env ZENITH_MAP_FILE /var/lib/zenith/map.yaml)
      calibration: $(dirname)/../calibration/sim_640x480.yaml
      robot: $(dirname)/../robots/default.yaml
      namespaces: $(env ZENITH_ROBOTS robot1)
      reference_id: $(env ZENITH_REFERENCE_ID 0)
