# The fleet in a browser: one page with the map, every robot discovery finds, the selected
# robot's debug overlay and the components' states (README, "Watching the fleet in a
# browser"). Its own lifecycle topics are under the namespace `web`.
#   ZENITH_WEB_BIND       address to listen on (default 127.0.0.1: this host only; 0.0.0.0
#                         in a container whose port is reached from outside it)
#   ZENITH_WEB_PORT       TCP port of the page (default 8080)
#   ZENITH_WEB_COMMANDS   true: lifecycle buttons on the page (default false: it only looks)
#   ZENITH_WEB_ROBOTS     robots to show, comma-separated (default: every robot)
container:
  name: web_monitor
  domain_id: $(env ZENITH_DOMAIN_ID 0)
  dds_config: $(env ZENITH_DDS_CONFIG $(dirname)/../cyclonedds-loopback.xml)  # "" for Cyclone defaults
  namespace: web
libraries: [zenith_components]
components:
  - type: zenith::WebMonitorComponent
    name: web_monitor
    parameters:
      bind_address: $(env ZENITH_WEB_BIND 127.0.0.1)
      port: $(env ZENITH_WEB_PORT 8080)
      allow_commands: $(env ZENITH_WEB_COMMANDS false)
      namespaces: $(env ZENITH_WEB_ROBOTS "")
