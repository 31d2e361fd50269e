#!/usr/bin/env bash
# A keystore as ROS 2's `ros2 security create_keystore` and `create_enclave` (sros2) make
# it, for tests on machines without ROS 2: the same layout, symlinks, names, keys,
# certificate extensions, default governance and default-policy permissions, written here
# with the openssl command line (sros2 itself uses Python's cryptography package).
#   sros2_keystore.sh create_keystore DIR DOMAIN
#   sros2_keystore.sh create_enclave DIR ENCLAVE DOMAIN
set -eu
command=$1 keystore=$2

p256_key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1" 2>/dev/null; }
smime_sign() {  # smime_sign IN OUT: S/MIME, clear text, detached, by the permissions CA
  openssl smime -sign -text -in "$1" -out "$2" -signer "$keystore/public/permissions_ca.cert.pem" \
    -inkey "$keystore/private/permissions_ca.key.pem"
}

create_keystore() {
  local domain=$1
  mkdir -p "$keystore/public" "$keystore/private" "$keystore/enclaves"
  p256_key "$keystore/private/ca.key.pem"
  openssl req -x509 -new -key "$keystore/private/ca.key.pem" -subj "/CN=sros2CA" -days 3650 \
    -sha256 -addext "basicConstraints=critical,CA:TRUE,pathlen:1" -out "$keystore/public/ca.cert.pem"
  for role in identity_ca permissions_ca; do
    ln -sf ca.cert.pem "$keystore/public/$role.cert.pem"
    ln -sf ca.key.pem "$keystore/private/$role.key.pem"
  done
  cat >"$keystore/enclaves/governance.xml" <<XML
<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains>
        <id>$domain</id>
      </domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
XML
  smime_sign "$keystore/enclaves/governance.xml" "$keystore/enclaves/governance.p7s"
}

create_enclave() {
  local enclave=$1 domain=$2
  local dir="$keystore/enclaves${enclave}"
  mkdir -p "$dir"
  local up
  up=$(realpath --relative-to="$dir" "$keystore")
  ln -sf "$up/public/identity_ca.cert.pem" "$dir/identity_ca.cert.pem"
  ln -sf "$up/public/permissions_ca.cert.pem" "$dir/permissions_ca.cert.pem"
  ln -sf "$up/enclaves/governance.p7s" "$dir/governance.p7s"
  p256_key "$dir/key.pem"
  openssl req -new -key "$dir/key.pem" -subj "/CN=${enclave//\//\\/}" -out "$dir/cert.csr"
  printf 'basicConstraints=CA:FALSE\n' >"$dir/cert.ext"
  openssl x509 -req -in "$dir/cert.csr" -CA "$keystore/public/identity_ca.cert.pem" \
    -CAkey "$keystore/private/identity_ca.key.pem" -CAcreateserial -CAserial "$dir/cert.srl" \
    -days 3650 -sha256 -extfile "$dir/cert.ext" -out "$dir/cert.pem" 2>/dev/null
  rm -f "$dir/cert.csr" "$dir/cert.ext" "$dir/cert.srl"
  # The validity of the certificate, as sros2 copies it into the grant.
  local before after
  before=$(date -u -d "$(openssl x509 -in "$dir/cert.pem" -noout -startdate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
  after=$(date -u -d "$(openssl x509 -in "$dir/cert.pem" -noout -enddate | cut -d= -f2)" +%Y-%m-%dT%H:%M:%S)
  # sros2's default policy (every topic, service and action) through its permissions.xsl,
  # with the graph topic its rmw implementations need; published and subscribed alike.
  local topics="" t
  for t in 'rq/*/_action/cancel_goalRequest' 'rq/*/_action/get_resultRequest' \
    'rq/*/_action/send_goalRequest' 'rq/*Request' 'rr/*/_action/cancel_goalReply' \
    'rr/*/_action/get_resultReply' 'rr/*/_action/send_goalReply' 'rr/*Reply' 'rt/*' \
    'rt/*/_action/feedback' 'rt/*/_action/status'; do
    topics+="${topics:+$'\n'}            <topic>$t</topic>"
  done
  cat >"$dir/permissions.xml" <<XML
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
    <grant name="$enclave">
      <subject_name>CN=$enclave</subject_name>
      <validity>
        <not_before>$before</not_before>
        <not_after>$after</not_after>
      </validity>
      <allow_rule>
        <domains>
          <id>$domain</id>
        </domains>
        <publish>
          <topics>
$topics
          </topics>
        </publish>
        <subscribe>
          <topics>
$topics
          </topics>
        </subscribe>
      </allow_rule>
      <allow_rule>
        <domains>
          <id>$domain</id>
        </domains>
        <publish>
          <topics>
            <topic>ros_discovery_info</topic>
          </topics>
        </publish>
        <subscribe>
          <topics>
            <topic>ros_discovery_info</topic>
          </topics>
        </subscribe>
      </allow_rule>
      <default>DENY</default>
    </grant>
  </permissions>
</dds>
XML
  smime_sign "$dir/permissions.xml" "$dir/permissions.p7s"
}

case $command in
  create_keystore) create_keystore "$3" ;;
  create_enclave) create_enclave "$3" "$4" ;;
  *) echo "usage: sros2_keystore.sh create_keystore DIR DOMAIN | create_enclave DIR ENCLAVE DOMAIN" >&2; exit 2 ;;
esac
