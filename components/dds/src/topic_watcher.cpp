// Topics from the built-in discovery topics.
#include "zenith/dds/topic_watcher.hpp"

#include <algorithm>

namespace zenith::dds {

TopicWatcher::TopicWatcher(const Participant& participant)
    : publications_(Check(
          dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr),
          "read DCPSPublication")),
      subscriptions_(Check(dds_create_reader(participant.get(), DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION,
                                             nullptr, nullptr),
                           "read DCPSSubscription")) {}

std::vector<std::string> TopicWatcher::Poll() {
  std::vector<std::string> fresh;
  const auto take = [&](const Entity& reader, bool writer) {
    constexpr int kBatch = 32;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const int n = Check(dds_take(reader.get(), samples, infos, kBatch, kBatch), "take endpoints");
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        const std::string key(reinterpret_cast<const char*>(e->key.v), sizeof e->key.v);
        const std::string topic = e->topic_name ? e->topic_name : "";
        if (topic.empty() || topic.rfind("DCPS", 0) == 0 || !endpoints_seen_.insert(key).second)
          continue;
        const bool first = topics_.count(topic) == 0;
        TopicEndpoints& t = topics_[topic];
        if (first) fresh.push_back(topic);
        t.types.insert(e->type_name ? e->type_name : "");
        (writer ? t.writers : t.readers)++;
      }
      if (n > 0) dds_return_loan(reader.get(), samples, n);
      if (n < kBatch) break;
    }
  };
  take(publications_, true);
  take(subscriptions_, false);
  std::sort(fresh.begin(), fresh.end());
  return fresh;
}

}  // namespace zenith::dds
