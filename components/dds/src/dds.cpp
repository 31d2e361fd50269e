#include "zenith/dds/dds.hpp"

namespace zenith::dds {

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

Qos::Qos(QosProfile profile) : qos_(dds_create_qos()) {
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
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 32);
      break;
    case QosProfile::kSensorData:
      dds_qset_reliability(qos_, DDS_RELIABILITY_BEST_EFFORT, 0);
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 5);
      break;
    case QosProfile::kSensorDataReliable:
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 5);
      break;
    case QosProfile::kLatched:
      dds_qset_reliability(qos_, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
      dds_qset_durability(qos_, DDS_DURABILITY_TRANSIENT_LOCAL);
      dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, 1);
      break;
  }
}

Participant::Participant(dds_domainid_t domain, const std::string& config) : domain_(domain) {
  if (!config.empty()) {
    const dds_entity_t created = dds_create_domain(domain, config.c_str());
    // Another participant of this process made the domain already: share it.
    if (created != DDS_RETCODE_PRECONDITION_NOT_MET)
      domain_entity_ = Entity(Check(created, "create domain"));
  }
  participant_ =
      Entity(Check(dds_create_participant(domain, nullptr, nullptr), "create participant"));
}

}  // namespace zenith::dds
