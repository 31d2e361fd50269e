// A thin RAII layer over the Cyclone DDS C API (Debian's Cyclone has no C++ binding).
//
// Entities are owned by move-only handles whose destructors delete them and never throw.
// Every DDS return code passes through one function, Check(), which turns failures into
// typed exceptions that say what was being done. Topic names follow ROS 2's mapping
// (rt/<namespace>/<name>); type names are the IDL's (pkg::msg::dds_::Type_).
#pragma once

#include <dds/dds.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace zenith::dds {

class Error : public std::runtime_error {
 public:
  Error(dds_return_t code, const std::string& what) : std::runtime_error(what), code_(code) {}
  dds_return_t code() const { return code_; }

 private:
  dds_return_t code_;
};
class TimeoutError : public Error {
 public:
  using Error::Error;
};
class BadParameterError : public Error {
 public:
  using Error::Error;
};
class PreconditionError : public Error {
 public:
  using Error::Error;
};
class OutOfResourcesError : public Error {
 public:
  using Error::Error;
};

// Returns rc when it is not an error; throws the typed Error naming `what` otherwise.
dds_return_t Check(dds_return_t rc, const char* what);
// The same for an entity of a topic: the message names it ("create writer on rt/...").
dds_return_t Check(dds_return_t rc, const char* what, const std::string& topic);

// "rt/<namespace>/<name>" as ROS 2 maps topic names; namespace may be empty.
std::string RosTopicName(const std::string& ros_namespace, const std::string& name);

// A DDS entity, deleted with its children when the handle goes.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  ~Entity() { Reset(); }
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      Reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  dds_entity_t get() const { return handle_; }

 private:
  void Reset() noexcept {
    if (handle_ > 0) dds_delete(handle_);  // return code ignored: destructors never throw
    handle_ = 0;
  }
  dds_entity_t handle_ = 0;
};

// QoS for each kind of data (ARCHITECTURE.md, "DDS conventions").
enum class QosProfile {
  kState,  // poses, observations, states: reliable, keep-last 10, volatile
  kMap,    // the map: reliable, transient-local, keep-last 1 (late joiners get it)
  kImage,  // frames: best effort, keep-last 1
  // requests and results: reliable, volatile; writers keep the last 32, readers keep all
  // (up to 1024 waiting): a request is taken, or counted by Reader::Lost(), never
  // overwritten unseen in the reader's history.
  kCommand,
  // ROS 2's sensor-data profile (rmw_qos_profile_sensor_data): best effort, keep-last 5,
  // volatile; what rviz2 and image_transport subscribers ask for.
  kSensorData,
  kSensorDataReliable,  // the same, reliable: for readers that ask for reliable images
  // A robot's camera model and mount: reliable, transient-local, keep-last 1, so that a
  // late joiner (the mapper) gets it; also matches best-effort, volatile readers.
  kLatched,
  // A map server's intake of observations: as kState for writers; readers keep all (up to
  // 1024 waiting), so that a sample is taken, or counted by Reader::Lost() when its
  // writer gave up on it, never overwritten unseen while the server is busy.
  kIntake,
};

class Qos {
 public:
  // for_reader: the reader's side of the profile (history may differ from the writer's).
  explicit Qos(QosProfile profile, bool for_reader = false);
  ~Qos() { dds_delete_qos(qos_); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

// A participant. `config` is Cyclone XML (a document or "file://path"), for example
// config/cyclonedds-loopback.xml; empty uses the defaults and the CYCLONEDDS_URI
// environment variable. Participants of one process on one domain share the domain (and
// the configuration of the first one). `name` is the participant's entity name (what
// DDS tools show); every participant carries ROS 2's USER_DATA, "enclave=/;".
class Participant {
 public:
  explicit Participant(dds_domainid_t domain, const std::string& config = "",
                       const std::string& name = "");
  dds_entity_t get() const { return participant_.get(); }
  dds_domainid_t domain() const { return domain_; }

 private:
  dds_domainid_t domain_;
  Entity domain_entity_;
  Entity participant_;
};

// A DDS entity's GUID (16 bytes): what ROS 2 calls its gid.
dds_guid_t GuidOf(dds_entity_t entity);
// Who wrote a sample a reader took: "writer <guid> of participant <guid>", from
// discovery's data on the matched writer; "an unknown writer" when it is gone.
std::string DescribeWriter(dds_entity_t reader, dds_instance_handle_t publication);

// Who is told of the readers and writers made while a NodeScope is active on a thread:
// the ROS 2 graph of a container (ros_graph.hpp), which lists them under their node.
class EndpointListener {
 public:
  virtual ~EndpointListener() = default;
  virtual void Added(const std::string& node_namespace, const std::string& node_name,
                     const dds_guid_t& guid, bool is_writer) = 0;
  virtual void Removed(const dds_guid_t& guid) = 0;
};

// While alive, readers and writers made on this thread belong to the node (ROS 2
// namespace and name) and are reported to the listener, and again when they go.
class NodeScope {
 public:
  NodeScope(EndpointListener& listener, std::string node_namespace, std::string node_name);
  ~NodeScope();
  NodeScope(const NodeScope&) = delete;
  NodeScope& operator=(const NodeScope&) = delete;
  static const NodeScope* Current();

  EndpointListener& listener;
  const std::string node_namespace, node_name;

 private:
  const NodeScope* outer_;
};

// Registers an endpoint with the current NodeScope (if any) and unregisters it when gone.
class EndpointRegistration {
 public:
  EndpointRegistration(dds_entity_t endpoint, bool is_writer);
  ~EndpointRegistration();
  EndpointRegistration(const EndpointRegistration&) = delete;
  EndpointRegistration& operator=(const EndpointRegistration&) = delete;

 private:
  EndpointListener* listener_ = nullptr;
  dds_guid_t guid_{};
};

// The descriptor of a generated C type; specialised with ZENITH_DDS_TYPE.
template <typename T>
struct TypeTraits;

#define ZENITH_DDS_TYPE(CType, descriptor_symbol)                                    \
  template <>                                                                        \
  struct zenith::dds::TypeTraits<CType> {                                            \
    static const dds_topic_descriptor_t* descriptor() { return &descriptor_symbol; } \
  }

template <typename T>
class Topic {
 public:
  Topic(const Participant& participant, const std::string& dds_name)
      : name_(dds_name),
        topic_(Check(dds_create_topic(participant.get(), TypeTraits<T>::descriptor(),
                                      dds_name.c_str(), nullptr, nullptr),
                     "create topic", dds_name)) {}
  dds_entity_t get() const { return topic_.get(); }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  Entity topic_;
};

template <typename T>
class Writer {
 public:
  Writer(const Participant& participant, const Topic<T>& topic, QosProfile profile)
      : writer_(
            Check(dds_create_writer(participant.get(), topic.get(), Qos(profile).get(), nullptr),
                  "create writer", topic.name())),
        registration_(writer_.get(), true) {}
  void Write(const T& sample) { Check(dds_write(writer_.get(), &sample), "write"); }
  // Number of matched readers.
  int Matched() const {
    dds_publication_matched_status_t status{};
    Check(dds_get_publication_matched_status(writer_.get(), &status), "publication matched status");
    return static_cast<int>(status.current_count);
  }
  dds_entity_t get() const { return writer_.get(); }

 private:
  Entity writer_;
  EndpointRegistration registration_;
};

template <typename T>
class Reader {
 public:
  Reader(const Participant& participant, const Topic<T>& topic, QosProfile profile)
      : reader_(Check(
            dds_create_reader(participant.get(), topic.get(), Qos(profile, true).get(), nullptr),
            "create reader", topic.name())),
        waitset_(Check(dds_create_waitset(participant.get()), "create waitset")),
        condition_(
            Check(dds_create_readcondition(reader_.get(), DDS_ANY_STATE), "create read condition")),
        registration_(reader_.get(), false) {
    Check(dds_waitset_attach(waitset_.get(), condition_.get(), 0), "attach read condition");
  }

  // Waits until a sample is available or the timeout passes; false on timeout.
  bool Wait(std::chrono::nanoseconds timeout) const {
    dds_attach_t triggered = 0;
    return Check(dds_waitset_wait(waitset_.get(), &triggered, 1, timeout.count()),
                 "wait for data") > 0;
  }

  // Takes up to `max` samples and calls f(const T&, const dds_sample_info_t&) for each
  // valid one; the samples are Cyclone's loans, valid only during the call. Returns how
  // many valid samples were passed on.
  template <typename F>
  int TakeEach(F&& f, int max = 16) {
    constexpr int kBatch = 16;
    void* samples[kBatch] = {};
    dds_sample_info_t infos[kBatch];
    int passed = 0;
    while (max > 0) {
      const int n = Check(dds_take(reader_.get(), samples, infos, kBatch,
                                   static_cast<uint32_t>(std::min(max, kBatch))),
                          "take");
      for (int i = 0; i < n; ++i) {
        if (infos[i].valid_data) {
          f(*static_cast<const T*>(samples[i]), infos[i]);
          ++passed;
        }
      }
      if (n > 0) dds_return_loan(reader_.get(), samples, n);
      if (n < kBatch) break;
      max -= n;
    }
    return passed;
  }

  // Number of matched writers.
  int Matched() const {
    dds_subscription_matched_status_t status{};
    Check(dds_get_subscription_matched_status(reader_.get(), &status),
          "subscription matched status");
    return static_cast<int>(status.current_count);
  }

  dds_entity_t get() const { return reader_.get(); }
  // Samples this reader will never get: a reliable writer dropped them before this
  // reader had them (the gap it announced). (Samples refused while the reader's history
  // was full are sent again by a reliable writer: not lost.)
  std::uint64_t Lost() const {
    dds_sample_lost_status_t lost{};
    Check(dds_get_sample_lost_status(reader_.get(), &lost), "sample lost status");
    return lost.total_count;
  }
  std::string WriterOf(const dds_sample_info_t& info) const {
    return DescribeWriter(reader_.get(), info.publication_handle);
  }

 private:
  Entity reader_;
  Entity waitset_;
  Entity condition_;
  EndpointRegistration registration_;
};

// Several readers waited on at once: a component that takes many robots' samples waits
// once for any of them, instead of in turn on each (which, with 50 robots, sleeps through
// the others' samples).
class WaitSet {
 public:
  explicit WaitSet(const Participant& participant)
      : waitset_(Check(dds_create_waitset(participant.get()), "create waitset")) {}
  // The reader must outlive this waitset's waits (its condition goes with the reader).
  template <typename R>
  void Attach(const R& reader) {
    Entity condition(
        Check(dds_create_readcondition(reader.get(), DDS_ANY_STATE), "create read condition"));
    Check(dds_waitset_attach(waitset_.get(), condition.get(), 0), "attach read condition");
    conditions_.push_back(std::move(condition));
  }
  // Until a sample is available on any attached reader or the timeout passes; false on
  // timeout.
  bool Wait(std::chrono::nanoseconds timeout) const {
    std::vector<dds_attach_t> triggered(std::max<std::size_t>(1, conditions_.size()));
    return Check(dds_waitset_wait(waitset_.get(), triggered.data(), triggered.size(),
                                  timeout.count()),
                 "wait for data") > 0;
  }

 private:
  Entity waitset_;
  std::vector<Entity> conditions_;
};

// A topic with its writer, and a topic with its reader: what components and tools use.
template <typename T>
class Publisher {
 public:
  Publisher(const Participant& participant, const std::string& topic_name, QosProfile profile)
      : topic_(participant, topic_name), writer_(participant, topic_, profile) {}
  void Write(const T& sample) { writer_.Write(sample); }
  int Matched() const { return writer_.Matched(); }
  const std::string& topic_name() const { return topic_.name(); }

 private:
  Topic<T> topic_;
  Writer<T> writer_;
};

template <typename T>
class Subscriber {
 public:
  Subscriber(const Participant& participant, const std::string& topic_name, QosProfile profile)
      : topic_(participant, topic_name), reader_(participant, topic_, profile) {}
  bool Wait(std::chrono::nanoseconds timeout) const { return reader_.Wait(timeout); }
  int Matched() const { return reader_.Matched(); }
  template <typename F>
  int TakeEach(F&& f, int max = 16) {
    return reader_.TakeEach(std::forward<F>(f), max);
  }
  const std::string& topic_name() const { return topic_.name(); }
  const Reader<T>& reader() const { return reader_; }
  std::uint64_t Lost() const { return reader_.Lost(); }

 private:
  Topic<T> topic_;
  Reader<T> reader_;
};

}  // namespace zenith::dds
