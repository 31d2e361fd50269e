#include "zenith/dds/dds.hpp"

#include "zenith/dds/security.hpp"

#include <cstdio>

namespace zenith::dds {

dds_return_t Check(dds_return_t rc, const char* what, const std::string& topic) {
  if (rc >= 0) return rc;
  const std::string on = std::string(what) + " on " + topic;
  if (rc == DDS_RETCODE_NOT_ALLOWED_BY_SECURITY)
    return Check(rc, (on + " (the enclave's permissions do not allow it)").c_str());
  return Check(rc, on.c_str());
}

dds_return_t Check(dds_return_t rc, const char* what) {
  if (rc >= 0) return rc;
  const std::string message = std::string("DDS: ") + what + " failed: " + dds_strretcode(rc);
  switch (rc) {
    case DDS_RETCODE_TIMEOUT:
      throw TimeoutError(rc, message);
    case DDS_RETCODE_BAD_PARAMETER:
      throw BadParameterError(rc, message);
    case DDS_RETCODE_PRECONDITION_NOT_MET:
    case DDS_RETCODE_NOT_ENABLED:
    case DDS_RETCODE_ILLEGAL_OPERATION:
    case DDS_RETCODE_INCONSISTENT_POLICY:
      throw PreconditionError(rc, message);
    case DDS_RETCODE_OUT_OF_RESOURCES:
      throw OutOfResourcesError(rc, message);
    default:
      throw Error(rc, message);
  }
}

std::string RosTopicName(const std::string& ros_namespace, const std::string& name) {
  std::string ns = ros_namespace;
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  while (!ns.empty() && ns.back() == '/') ns.pop_back();
  std::string topic = name;
  while (!topic.empty() && topic.front() == '/') topic.erase(topic.begin());
  return ns.empty() ? "rt/" + topic : "rt/" + ns + "/" + topic;
}

namespace {

// Reliable; writers keep the last `writer_depth`, readers keep all (up to 1024 waiting).
void ReliableReadersKeepAll(dds_qos_t* qos, bool for_reader, int writer_depth) {
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  if (for_reader) {
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(qos, 1024, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, writer_depth);
  }
}

}  // namespace

Qos::Qos(QosProfile profile, bool for_reader) : qos_(dds_create_qos()) {
  switch (profile) {
    case QosProfile::kState:
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 10);
      break;
    case QosProfile::kMap:
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case QosProfile::kImage:
      dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 1);
      break;
    case QosProfile::kCommand:
      ReliableReadersKeepAll(qos_, for_reader, 32);
      break;
    case QosProfile::kSensorData:
      dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 5);
      break;
    case QosProfile::kSensorDataReliable:
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 5);
      break;
    case QosProfile::kIntake:
      ReliableReadersKeepAll(qos_, for_reader, 10);
      break;
    case QosProfile::kLatched:
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
}

Participant::Participant(dds_domainid_t domain, const std::string& config, const std::string& name)
    : domain_(domain) {
  if (!config.empty()) {
    const dds_entity_t created = dds_create_domain(domain, config.c_str());
    // Another participant of this process made the domain already: share it.
    if (created != DDS_RETCODE_PRECONDITION_NOT_MET)
      domain_entity_ = Entity(Check(created, "create domain"));
  }
  const std::optional<EnclaveFiles> security = SecurityFromEnvironment();
  dds_qos_t* qos = dds_create_qos();
  // ROS 2 (Foxy and later) puts the security enclave in the participant's USER_DATA.
  const std::string user_data = "enclave=" + (security ? security->enclave : "/") + ";";
  dds_qset_userdata(qos, user_data.data(), user_data.size());
  if (security) ApplySecurity(qos, *security);
  if (!name.empty()) dds_qset_entity_name(qos, name.c_str());
  const dds_entity_t participant = dds_create_participant(domain, qos, nullptr);
  dds_delete_qos(qos);
  participant_ = Entity(Check(participant, "create participant"));
}

dds_guid_t GuidOf(dds_entity_t entity) {
  dds_guid_t guid{};
  Check(dds_get_guid(entity, &guid), "get guid");
  return guid;
}

namespace {
std::string GuidText(const dds_guid_t& guid) {
  char text[40];
  const unsigned char* v = guid.v;
  std::snprintf(text, sizeof text,
                "%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x:%02x%02x%02x%02x", v[0], v[1],
                v[2], v[3], v[4], v[5], v[6], v[7], v[8], v[9], v[10], v[11], v[12], v[13], v[14],
                v[15]);
  return text;
}
}  // namespace

std::string DescribeWriter(dds_entity_t reader, dds_instance_handle_t publication) {
  dds_builtintopic_endpoint_t* writer = dds_get_matched_publication_data(reader, publication);
  if (!writer) return "an unknown writer";
  const std::string text =
      "writer " + GuidText(writer->key) + " of participant " + GuidText(writer->participant_key);
  dds_builtintopic_free_endpoint(writer);
  return text;
}

namespace {
thread_local const NodeScope* g_current_scope = nullptr;
}  // namespace

NodeScope::NodeScope(EndpointListener& l, std::string ns, std::string name)
    : listener(l),
      node_namespace(std::move(ns)),
      node_name(std::move(name)),
      outer_(g_current_scope) {
  g_current_scope = this;
}
NodeScope::~NodeScope() { g_current_scope = outer_; }
const NodeScope* NodeScope::Current() { return g_current_scope; }

EndpointRegistration::EndpointRegistration(dds_entity_t endpoint, bool is_writer) {
  const NodeScope* scope = NodeScope::Current();
  if (!scope) return;
  guid_ = GuidOf(endpoint);
  listener_ = &scope->listener;
  listener_->Added(scope->node_namespace, scope->node_name, guid_, is_writer);
}
EndpointRegistration::~EndpointRegistration() {
  if (listener_) listener_->Removed(guid_);
}

}  // namespace zenith::dds
