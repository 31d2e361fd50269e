# DDS Security for docker/compose.fleet.yaml: every container authenticates, is
# access-controlled and encrypts (Enforce: no credentials, no start). Each container
# mounts, read-only, only what its own enclave needs from the keystore at ZENITH_KEYSTORE
# (made with `zenith security`; README, "Securing a fleet"): its enclave folder, the CA
# certificates and the governance, never another enclave's key nor the CA's key. The
# files must be readable by the image's user `zenith` (make the keystore as that user,
# as test/docker/fleet_test.sh does, or chown the enclave folders to its uid).
#   ZENITH_KEYSTORE=/srv/zenith/keystore docker-compose -f docker/compose.fleet.yaml \
#     -f docker/compose.secure.yaml up -d
# Enclaves: /fleet/map_server (role map_server, namespace fleet), /fleet/robot1..4
# (robot), and for the checker ZENITH_CHECKER_ENCLAVE (default /site/monitor).
x-security: &security
  ROS_SECURITY_ENABLE: "true"
  ROS_SECURITY_STRATEGY: Enforce
  ROS_SECURITY_KEYSTORE: /etc/zenith/keystore

x-keystore-public: &public ${ZENITH_KEYSTORE:?set ZENITH_KEYSTORE}/public:/etc/zenith/keystore/public:ro
x-governance: &governance ${ZENITH_KEYSTORE}/enclaves/governance.p7s:/etc/zenith/keystore/enclaves/governance.p7s:ro

services:
  map_server:
    environment: {<<: *security, ROS_SECURITY_ENCLAVE: /fleet/map_server}
    volumes:
      - *public
      - *governance
      - ${ZENITH_KEYSTORE}/enclaves/fleet/map_server:/etc/zenith/keystore/enclaves/fleet/map_server:ro
  robot1:
    environment: {<<: *security, ROS_SECURITY_ENCLAVE: /fleet/robot1}
    volumes:
      - *public
      - *governance
      - ${ZENITH_KEYSTORE}/enclaves/fleet/robot1:/etc/zenith/keystore/enclaves/fleet/robot1:ro
  robot2:
    environment: {<<: *security, ROS_SECURITY_ENCLAVE: /fleet/robot2}
    volumes:
      - *public
      - *governance
      - ${ZENITH_KEYSTORE}/enclaves/fleet/robot2:/etc/zenith/keystore/enclaves/fleet/robot2:ro
  robot3:
    environment: {<<: *security, ROS_SECURITY_ENCLAVE: /fleet/robot3}
    volumes:
      - *public
      - *governance
      - ${ZENITH_KEYSTORE}/enclaves/fleet/robot3:/etc/zenith/keystore/enclaves/fleet/robot3:ro
  robot4:
    environment: {<<: *security, ROS_SECURITY_ENCLAVE: /fleet/robot4}
    volumes:
      - *public
      - *governance
      - ${ZENITH_KEYSTORE}/enclaves/fleet/robot4:/etc/zenith/keystore/enclaves/fleet/robot4:ro
  checker:
    environment: {<<: *security, ROS_SECURITY_ENCLAVE: "${ZENITH_CHECKER_ENCLAVE:-/site/monitor}"}
    volumes:
      - *public
      - *governance
      - ${ZENITH_KEYSTORE}/enclaves${ZENITH_CHECKER_ENCLAVE:-/site/monitor}:/etc/zenith/keystore/enclaves${ZENITH_CHECKER_ENCLAVE:-/site/monitor}:ro
